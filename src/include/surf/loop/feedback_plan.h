// The feedback rounds of a run, computed from its configuration alone: what Experiment does step by step
// (spec §1), for a reward learner that sees only the transitions (a bag replayed into reward_node).
#pragma once

#include <cstdint>
#include <vector>

#include "surf/loop/experiment_config.h"

namespace surf {

struct PlannedRound {
  int64_t step = 0;     // the round happens before this step's transition (the learner holds steps 0..step-1)
  int max_queries = 0;  // min(per_round, what is left of the budget)
};

// The first round at seed + pre-training steps, then one every feedback.interval steps while budget and steps
// remain; empty for sac. Every round asks all it may, as PreferenceLearner does (SKIP labels count as asked).
std::vector<PlannedRound> planned_feedback_rounds(const ExperimentConfig& config);

}  // namespace surf
