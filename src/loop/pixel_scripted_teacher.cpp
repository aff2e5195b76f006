#include "surf/loop/pixel_scripted_teacher.h"

#include <algorithm>
#include <string>
#include <utility>

#include "surf/common/check.h"
#include "surf/loop/pixel_labeller.h"

namespace surf {

PixelScriptedTeacher::PixelScriptedTeacher(teacher::TeacherConfig config, uint64_t run_seed)
    : teacher_(std::move(config)), run_seed_(run_seed) {}

std::vector<int> PixelScriptedTeacher::label(const rl::FrameReplay& replay, const PixelQuerySpec& spec,
                                             const std::vector<PixelPair>& pairs,
                                             const std::vector<double>& recent_true_returns, int session) {
  const int length = spec.stored_steps();
  require(teacher_.config().segment.stored_steps() == length && teacher_.config().segment.margin == spec.shift,
          "pixel teacher: its segment geometry is not the queries'");
  const auto& episodes = replay.episodes();
  auto rewards_of = [&](const PixelSegment& s, teacher::RewardMatrix& into, Eigen::Index row) {
    const auto it = std::find_if(episodes.begin(), episodes.end(),
                                 [&](const rl::FrameReplay::Episode& e) { return e.id == s.episode_id; });
    if (it == episodes.end())
      throw std::runtime_error(str("pixel teacher: episode ", s.episode_id, " is no longer in the frame replay"));
    for (int i = 0; i < length; ++i) into(row, i) = it->true_reward[static_cast<size_t>(s.start + i)];
  };
  const auto n = static_cast<Eigen::Index>(pairs.size());
  teacher::RewardMatrix first(n, length), second(n, length);
  for (Eigen::Index p = 0; p < n; ++p) {
    rewards_of(pairs[static_cast<size_t>(p)].first, first, p);
    rewards_of(pairs[static_cast<size_t>(p)].second, second, p);
  }
  teacher_.update_thresholds(recent_true_returns, session == 0);
  Rng rng(teacher::teacher_round_seed(run_seed_, session));
  const std::vector<teacher::Preference> answers = teacher_.label(first, second, rng);
  std::vector<int> labels;
  labels.reserve(answers.size());
  for (teacher::Preference a : answers)
    labels.push_back(a == teacher::Preference::kSecond ? 1 : a == teacher::Preference::kFirst ? 0 : kPixelNoLabel);
  return labels;
}

}  // namespace surf
