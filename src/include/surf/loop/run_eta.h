// The remaining wall time of a run, for progress lines: the environment and agent steps still to come at the
// rate measured outside feedback rounds, plus the feedback rounds still to come at the cost measured so far.
// A SURF round's reward training grows with the labels (ceil(surf_update * labelled / batch) Adam steps), so its
// cost is seconds per reward step times each remaining round's planned steps; a PEBBLE round (epochs with an
// early stop) costs the mean of the rounds so far. Pixel runs: a SURF-pixel session has
// reward_update * ceil(min(labelled, pixels.labelled_capacity) / batch) iterations of every member.
#pragma once

#include <cstdint>
#include <vector>

#include "surf/loop/experiment_config.h"
#include "surf/loop/feedback_plan.h"
#include "surf/loop/reward_learning.h"

namespace surf {

class RunEta {
 public:
  explicit RunEta(const ExperimentConfig& config);

  // After each feedback round. `this_process` false: a round before a resume (from feedback.csv), whose cost
  // counts for the rounds to come but whose time is not in this process's elapsed time.
  void add_round(const FeedbackRoundStats& round, bool this_process = true);
  // Seconds left after `step` steps taken in `elapsed_s` (counted since `start_step`, where this process
  // began); NaN before any step was timed. Rounds still to come are included once one round was measured;
  // before that rounds_measured() is false and only the steps are counted.
  double remaining_seconds(int64_t step, double elapsed_s, int64_t start_step = 0) const;
  bool rounds_measured() const { return measured_rounds_ > 0; }
  // The predicted seconds of the planned rounds after `step` (0 while rounds_measured() is false).
  double rounds_left_seconds(int64_t step) const;
  // The seconds of the rounds this process ran (for a step rate measured outside them).
  double process_round_seconds() const { return process_round_seconds_; }
  int rounds_planned() const { return static_cast<int>(plan_.size()); }
  // The 1-based number of the round at or after `step`'s position in the plan (for "round 3/10").
  int round_number(int64_t step) const;

 private:
  double round_cost(int index) const;  // predicted seconds of planned round `index`

  std::vector<PlannedRound> plan_;
  bool surf_;
  bool pixels_;
  int surf_update_, batch_, members_;
  int64_t labelled_capacity_;
  int64_t steps_;
  int measured_rounds_ = 0;
  double round_seconds_ = 0.0;  // measured rounds, total
  double process_round_seconds_ = 0.0;  // those of this process
  double reward_steps_ = 0.0;   // their reward-model steps
  double labelled_fraction_ = 1.0;  // labelled / asked so far (skips and equal labels of noisy teachers)
};

}  // namespace surf
