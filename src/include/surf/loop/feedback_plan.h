// The feedback schedule of a run (spec §1), computed from its configuration alone and used by every part that
// needs it: the in-process experiment, the reward node (to check the agent's requests), the replay of a bag into
// reward_node, and progress reports. The first round at seed + pre-training steps, then one every
// feedback.interval steps while steps and budget remain; min(per-round size, what is left of the budget) each.
#pragma once

#include <cstdint>
#include <vector>

#include "surf/loop/experiment_config.h"

namespace surf {

struct PlannedRound {
  int64_t step = 0;     // the round happens before this step's transition (the learner holds steps 0..step-1)
  int max_queries = 0;  // min(per_round, what is left of the budget)
};

class FeedbackSchedule {
 public:
  explicit FeedbackSchedule(const ExperimentConfig& config);

  bool uses_feedback() const { return uses_feedback_; }  // false for sac
  int64_t first_step() const { return first_step_; }
  int64_t interval() const { return interval_; }
  int budget() const { return budget_; }
  // The queries of a round at `step` after `asked` queries: feedback.per_round (reward_schedule constant), truncated
  // to the budget left; 0 when the budget is spent.
  int queries(int64_t step, int asked) const;
  // Every round of an uninterrupted run, in order (each asks all it may: SKIP labels count as asked).
  std::vector<PlannedRound> rounds() const;

 private:
  bool uses_feedback_;
  int64_t first_step_, interval_, steps_;
  int budget_, per_round_;
};

// FeedbackSchedule(config).rounds().
std::vector<PlannedRound> planned_feedback_rounds(const ExperimentConfig& config);

}  // namespace surf
