#include "surf/loop/feedback_plan.h"

#include <algorithm>

namespace surf {

FeedbackSchedule::FeedbackSchedule(const ExperimentConfig& c)
    : uses_feedback_(c.method != "sac"),
      first_step_(c.schedule.seed_steps + c.schedule.unsup_steps),
      interval_(c.feedback.interval),
      steps_(c.steps),
      budget_(c.feedback.budget),
      per_round_(c.feedback.per_round) {}

int FeedbackSchedule::queries(int64_t /*step*/, int asked) const {
  if (!uses_feedback_) return 0;
  return std::max(0, std::min(per_round_, budget_ - asked));
}

std::vector<PlannedRound> FeedbackSchedule::rounds() const {
  std::vector<PlannedRound> out;
  if (!uses_feedback_) return out;
  int asked = 0;
  for (int64_t step = first_step_; step < steps_ && asked < budget_; step += interval_) {
    const int n = queries(step, asked);
    out.push_back(PlannedRound{step, n});
    asked += n;
  }
  return out;
}

std::vector<PlannedRound> planned_feedback_rounds(const ExperimentConfig& config) {
  return FeedbackSchedule(config).rounds();
}

}  // namespace surf
