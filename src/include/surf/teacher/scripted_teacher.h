// B-Pref scripted teachers (spec §4): one parameterised teacher that answers preference queries from the true
// per-step rewards of the two segments. Presets: oracle, noisy, myopic, mistake, skip, equal.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "surf/common/rng.h"
#include "surf/common/segment_geometry.h"
#include "surf/teacher/preference.h"

namespace surf::teacher {

// Per-step true rewards of a batch of segments: one row per pair, one column per step.
using RewardMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct TeacherConfig {
  double beta = -1.0;        // rationality; <= 0: deterministic (perfectly rational) choice
  double gamma = 1.0;        // myopic discount: step t of H weighted gamma^(H-1-t)
  double eps_mistake = 0.0;  // probability of flipping the label
  double eps_skip = 0.0;     // skip threshold factor (of the margin)
  double eps_equal = 0.0;    // "equally preferable" threshold factor (of the margin)
  // The segments' shape: the teacher judges steps [label_start, + label_steps) of segments of stored_steps()
  // (PEBBLE {50, 0}: the whole segment; SURF {50, 5}: steps 5..54 of 60). label() refuses other lengths.
  SegmentGeometry segment;
  // SURF reference quirk: after the skip filter the sums used for the equal test are recomputed over the WHOLE
  // segment (all 60 steps), not the labelled window. Only matters when the skip threshold is > 0.
  bool skip_recomputes_whole_segment = true;
  // Reference quirk: the threshold is margin*eps at the first round and margin*eps^2 at later rounds (the loop
  // pre-multiplies by eps and the setter multiplies again). false -> margin*eps at every round.
  bool threshold_double_multiplication = true;
  // The thresholds' margin = mean(recent true returns) * segment.label_steps / episode_length (as the reference:
  // its cfg segment, 50, also in SURF).
  int episode_length = 1000;
};

// Named presets with the B-Pref README values: "oracle" (beta=-1, gamma=1, all eps 0), "noisy" (beta=1),
// "myopic" (gamma=0.9), "mistake" (eps_mistake=0.1), "skip" (eps_skip=0.1), "equal" (eps_equal=0.1).
// Window / quirk fields keep their defaults. Unknown names throw.
TeacherConfig teacher_preset(const std::string& name);
std::vector<std::string> teacher_preset_names();

// The seed of a scripted teacher's random draws in one feedback round: a function of the run seed and the
// round only, so the in-process runner, a teacher node and a restarted teacher node draw the same labels.
uint64_t teacher_round_seed(uint64_t run_seed, int feedback_round);

class ScriptedTeacher {
 public:
  explicit ScriptedTeacher(TeacherConfig config);

  const TeacherConfig& config() const { return config_; }

  // Sets the skip / equal thresholds before a round from the recent true episode returns (spec §1, §4.1).
  // `first_round` selects margin*eps (first) or margin*eps^2 (later, with the quirk on).
  void update_thresholds(const std::vector<double>& recent_true_returns, bool first_round);
  // Sets the thresholds directly (absolute return units).
  void set_thresholds(double skip_threshold, double equal_threshold);
  double skip_threshold() const { return skip_threshold_; }
  double equal_threshold() const { return equal_threshold_; }

  // Labels n pairs from the per-step true rewards of the first and second segments ([n x L] each, same shape).
  // Returns one Preference per pair (kSkip for pairs dropped by the skip filter; all kSkip if every pair is).
  // Random draws (noisy choice, mistakes) come from `rng`, only for pairs that were not skipped.
  std::vector<Preference> label(const RewardMatrix& rewards_first, const RewardMatrix& rewards_second,
                                Rng& rng) const;

 private:
  TeacherConfig config_;
  double skip_threshold_ = 0.0;
  double equal_threshold_ = 0.0;
};

}  // namespace surf::teacher
