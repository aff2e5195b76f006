#include "surf/loop/feedback_plan.h"

#include <algorithm>

namespace surf {

std::vector<PlannedRound> planned_feedback_rounds(const ExperimentConfig& config) {
  std::vector<PlannedRound> rounds;
  if (config.method == "sac") return rounds;
  int asked = 0;
  for (int64_t step = config.schedule.seed_steps + config.schedule.unsup_steps;
       step < config.steps && asked < config.feedback.budget; step += config.feedback.interval) {
    const int n = std::min(config.feedback.per_round, config.feedback.budget - asked);
    rounds.push_back(PlannedRound{step, n});
    asked += n;
  }
  return rounds;
}

}  // namespace surf
