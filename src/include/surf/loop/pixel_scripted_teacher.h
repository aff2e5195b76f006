// The B-Pref scripted teachers of the state runs (noisy, myopic, mistake, skip, equal: feedback.teacher) for a
// pixel run's pairs (docs/pixels.md, "Teachers"): each pair's stored segments' true rewards from the frame replay go
// to the same ScriptedTeacher the state loop uses, judged on the central H steps, with its thresholds from the run's
// recent true returns and its draws from teacher_round_seed(run seed, session). The pixel loss takes hard labels
// only, so EQUAL (like SKIP) leaves a pair without a label. feedback.teacher=oracle keeps label_pixel_pairs.
#pragma once

#include <cstdint>
#include <vector>

#include "surf/loop/pixel_preferences.h"
#include "surf/rl/frame_replay.h"
#include "surf/teacher/scripted_teacher.h"

namespace surf {

class PixelScriptedTeacher {
 public:
  // `config` as teacher_config() makes it, with segment = {H, w} and episode_length in agent steps.
  PixelScriptedTeacher(teacher::TeacherConfig config, uint64_t run_seed);

  // Session `session`'s labels for `pairs`: 1 (the second segment), 0 (the first) or kPixelNoLabel.
  std::vector<int> label(const rl::FrameReplay& replay, const PixelQuerySpec& spec, const std::vector<PixelPair>& pairs,
                         const std::vector<double>& recent_true_returns, int session);
  const teacher::ScriptedTeacher& teacher() const { return teacher_; }

 private:
  teacher::ScriptedTeacher teacher_;
  uint64_t run_seed_;
};

}  // namespace surf
