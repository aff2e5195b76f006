#include "surf/loop/run_eta.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "surf/loop/pixel_surf.h"
#include "surf/reward/reward_update.h"

namespace surf {

RunEta::RunEta(const ExperimentConfig& c)
    : plan_(FeedbackSchedule(c).rounds()),
      // Rounds of ceil(update * N / batch) steps (QPA's schedule may stop early: then an upper bound).
      surf_(c.learner_method() == "surf" || c.qpa.schedule),
      pixels_(c.pixels_run()),
      surf_update_(c.qpa.schedule ? c.qpa.update : c.reward.surf_update),
      batch_(c.reward.batch),
      members_(c.reward.ensemble),
      labelled_capacity_(c.pixels.labelled_capacity),
      steps_(c.steps) {}

void RunEta::add_round(const FeedbackRoundStats& r, bool this_process) {
  ++measured_rounds_;
  round_seconds_ += r.seconds;
  if (this_process) process_round_seconds_ += r.seconds;
  reward_steps_ += double(r.update.steps);
  if (r.total_feedback > 0) labelled_fraction_ = double(r.labelled_feedback) / double(r.total_feedback);
}

int RunEta::round_number(int64_t step) const {
  int n = 0;
  for (const auto& r : plan_)
    if (r.step < step) ++n;
  return std::min<int>(n + 1, static_cast<int>(plan_.size()));
}

double RunEta::round_cost(int index) const {
  if (!surf_ || reward_steps_ <= 0) return round_seconds_ / measured_rounds_;
  int asked = 0;
  for (int i = 0; i <= index; ++i) asked += plan_[i].max_queries;
  const auto labelled = static_cast<int64_t>(std::lround(asked * labelled_fraction_));
  // A pixel session's update.steps count every member's iterations (a state round's, the ensemble's).
  const double planned =
      pixels_ ? double(pixel_surf_iterations(surf_update_, std::min(labelled, labelled_capacity_), batch_)) * members_
              : double(reward::surf_iterations(surf_update_, labelled, batch_));
  return round_seconds_ / reward_steps_ * planned;
}

double RunEta::rounds_left_seconds(int64_t step) const {
  double left = 0.0;
  if (measured_rounds_ > 0)
    for (int i = 0; i < static_cast<int>(plan_.size()); ++i)
      if (plan_[i].step > step) left += round_cost(i);  // a round at `step` itself has run (or is running)
  return left;
}

double RunEta::remaining_seconds(int64_t step, double elapsed_s, int64_t start_step) const {
  const double stepping = elapsed_s - process_round_seconds_;
  const int64_t timed = step - start_step;
  if (timed <= 0 || stepping <= 0) return std::numeric_limits<double>::quiet_NaN();
  return double(steps_ - step) * stepping / double(timed) + rounds_left_seconds(step);
}

}  // namespace surf
