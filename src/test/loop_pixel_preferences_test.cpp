// Queries on the frame replay for the pixel reward model (spec/pixels.md §6): pairs only from the latest
// complete episodes with starts that leave room for the stack, the perfect teacher's labels on the central
// steps, the model input assembled from the right stacks and actions, PEBBLE-pixel training learning the
// preferences of a synthetic replay whose reward is the brightness of the last frame seen, and the relabel.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "surf/loop/pixel_labeller.h"
#include "surf/loop/pixel_preferences.h"
#include "surf/loop/pixel_scripted_teacher.h"

namespace surf {
namespace {

using nn::Matrix;

constexpr int kSide = 20, kSteps = 30;

rl::FrameReplayConfig replay_config(int64_t capacity = 100000) {
  rl::FrameReplayConfig c;
  c.channels = 1;
  c.height = c.width = kSide;
  c.action_dim = 2;
  c.frame_stack = 3;
  c.capacity = capacity;
  return c;
}

// `episodes` complete episodes of kSteps steps (and one open one when `open`). Frames are uniform grey of a random
// brightness; the true reward of action t is the brightness of frame t - 1 (the newest frame it was taken on) / 255.
rl::FrameReplay brightness_replay(int episodes, bool open, uint64_t seed, int64_t capacity = 100000) {
  rl::FrameReplay replay(replay_config(capacity));
  Rng rng(seed);
  std::vector<uint8_t> frame(replay.frame_bytes());
  for (int e = 0; e < episodes + (open ? 1 : 0); ++e) {
    int last = static_cast<int>(rng.integer(0, 255));
    std::fill(frame.begin(), frame.end(), static_cast<uint8_t>(last));
    replay.start_episode(frame.data());
    for (int t = 1; t <= kSteps; ++t) {
      const float reward = last / 255.0f;
      last = static_cast<int>(rng.integer(0, 255));
      std::fill(frame.begin(), frame.end(), static_cast<uint8_t>(last));
      const Eigen::Vector2f a(static_cast<float>(rng.uniform(-1, 1)), static_cast<float>(rng.uniform(-1, 1)));
      replay.add(frame.data(), a, 0.0f, reward);
    }
    if (e < episodes) replay.end_episode();
  }
  return replay;
}

reward::PixelRewardConfig model_config() {
  reward::PixelRewardConfig c;
  c.encoder.channels = 3;
  c.encoder.height = c.encoder.width = kSide;
  c.encoder.filters = 4;
  c.action_dim = 2;
  c.members = 2;
  c.hidden = {16, 16};
  c.lr = 1e-3f;  // the test's budget (S: 3e-5 over many more steps)
  return c;
}

PixelQuerySpec query_spec() {
  PixelQuerySpec q;
  q.label_steps = 6;
  q.shift = 2;  // stored segments of 10 steps
  q.recent_episodes = 20;
  return q;
}

TEST(PixelPreferencesTest, PairsComeFromTheLatestCompleteEpisodesWithRoomForTheStack) {
  const rl::FrameReplay replay = brightness_replay(25, /*open=*/true, 1);
  Rng rng(2);
  const PixelQuerySpec q = query_spec();
  const auto pairs = sample_pixel_pairs(replay, 500, q, rng);
  ASSERT_EQ(pairs.size(), 500u);
  std::vector<int> seen(26, 0);
  for (const PixelPair& p : pairs) {
    for (const PixelSegment& s : {p.first, p.second}) {
      EXPECT_GE(s.episode_id, 5u);   // the latest 20 of the 25 complete ones (ids 5 .. 24)
      EXPECT_LE(s.episode_id, 24u);  // never the open episode (id 25)
      EXPECT_GE(s.start, 1);
      EXPECT_LE(s.start, kSteps - (q.stored_steps() + 2) + 1);
      ++seen[s.episode_id];
    }
    EXPECT_EQ(p.label, -1);
  }
  for (int id = 5; id <= 24; ++id) EXPECT_GT(seen[id], 0) << id;
  Rng again(3);
  EXPECT_THROW(sample_pixel_pairs(brightness_replay(0, true, 1), 1, q, again), std::logic_error);
}

// The central H true rewards of a segment, summed in step order (no eviction in these replays: position = id).
double central_sum(const rl::FrameReplay& replay, const PixelQuerySpec& q, const PixelSegment& s) {
  double sum = 0;
  for (int i = q.shift; i < q.shift + q.label_steps; ++i) sum += replay.episodes()[s.episode_id].true_reward[s.start + i];
  return sum;
}

TEST(PixelPreferencesTest, LabelsSumTheCentralTrueRewards) {
  const rl::FrameReplay replay = brightness_replay(4, false, 4);
  Rng rng(5);
  const PixelQuerySpec q = query_spec();
  auto pairs = sample_pixel_pairs(replay, 200, q, rng);
  label_pixel_pairs(replay, q, pairs);
  for (const PixelPair& p : pairs) {
    const double sums[2] = {central_sum(replay, q, p.first), central_sum(replay, q, p.second)};
    EXPECT_EQ(p.label, sums[0] < sums[1] ? 1 : 0);
  }
}

// PixelScriptedTeacher on the same pairs: `preset`'s B-Pref teacher judging the central H of the stored H + 2w.
PixelScriptedTeacher pixel_teacher(const std::string& preset, const PixelQuerySpec& q) {
  teacher::TeacherConfig c = teacher::teacher_preset(preset);
  c.segment.label_steps = q.label_steps;
  c.segment.margin = q.shift;
  c.episode_length = kSteps;
  return PixelScriptedTeacher(c, /*run_seed=*/17);
}

TEST(PixelPreferencesTest, ScriptedTeachersJudgeTheCentralStepsAsTheirPresetSays) {
  const rl::FrameReplay replay = brightness_replay(6, false, 21);
  Rng rng(22);
  const PixelQuerySpec q = query_spec();
  auto oracle = sample_pixel_pairs(replay, 300, q, rng);
  label_pixel_pairs(replay, q, oracle);
  const std::vector<double> returns(10, 15.0);  // margin = 15 * H / episode length = 3
  // The rational B-Pref teacher is the perfect one: the central window, not the stored margins.
  EXPECT_EQ(pixel_teacher("oracle", q).label(replay, q, oracle, returns, 0),
            [&] { std::vector<int> y; for (const auto& p : oracle) y.push_back(p.label); return y; }());
  // mistake: about 10 % flipped, the same draws for the same session, others for the next one.
  PixelScriptedTeacher mistake = pixel_teacher("mistake", q);
  const std::vector<int> m0 = mistake.label(replay, q, oracle, returns, 0);
  int flipped = 0;
  for (size_t i = 0; i < oracle.size(); ++i) flipped += m0[i] != oracle[i].label ? 1 : 0;
  EXPECT_GT(flipped, 10);
  EXPECT_LT(flipped, 55);
  EXPECT_EQ(pixel_teacher("mistake", q).label(replay, q, oracle, returns, 0), m0);
  EXPECT_NE(mistake.label(replay, q, oracle, returns, 1), m0);
  // equal: no label exactly where the central sums differ by less than margin * 0.1 (first session), else rational.
  PixelScriptedTeacher equal = pixel_teacher("equal", q);
  const std::vector<int> e0 = equal.label(replay, q, oracle, returns, 0);
  EXPECT_DOUBLE_EQ(equal.teacher().equal_threshold(), 0.3);
  int none = 0;
  for (size_t i = 0; i < oracle.size(); ++i) {
    const double d = std::abs(central_sum(replay, q, oracle[i].first) - central_sum(replay, q, oracle[i].second));
    EXPECT_EQ(e0[i], d < 0.3 ? kPixelNoLabel : oracle[i].label) << i << ": difference " << d;
    none += e0[i] == kPixelNoLabel ? 1 : 0;
  }
  EXPECT_GT(none, 5) << "the check must see some equal pairs";
  // skip: no label where neither central sum exceeds the threshold.
  PixelScriptedTeacher skip = pixel_teacher("skip", q);
  const std::vector<int> s0 = skip.label(replay, q, oracle, {125.0}, 0);  // margin 25, threshold 2.5
  int skipped = 0;
  for (size_t i = 0; i < oracle.size(); ++i) {
    const double best = std::max(central_sum(replay, q, oracle[i].first), central_sum(replay, q, oracle[i].second));
    EXPECT_EQ(s0[i] == kPixelNoLabel, !(best > 2.5)) << i << ": best " << best;
    skipped += s0[i] == kPixelNoLabel ? 1 : 0;
  }
  EXPECT_GT(skipped, 0);
  PixelQuerySpec other = q;
  other.shift = 1;
  EXPECT_THROW(pixel_teacher("noisy", q).label(replay, other, oracle, returns, 0), std::invalid_argument);
}

TEST(PixelPreferencesTest, GatheredRowsAreTheStackBeforeEachActionAndTheAction) {
  const rl::FrameReplay replay = brightness_replay(3, false, 6);
  Rng rng(7);
  const PixelQuerySpec q = query_spec();
  auto pairs = sample_pixel_pairs(replay, 3, q, rng);
  label_pixel_pairs(replay, q, pairs);
  reward::PixelSegmentPairs input;
  gather_pixel_pairs(replay, q, pairs, input);
  ASSERT_EQ(input.length, q.stored_steps());
  const size_t bytes = replay.frame_bytes() * 3;
  std::vector<uint8_t> expected(bytes);
  for (size_t p = 0; p < pairs.size(); ++p) {
    for (int i = 0; i < input.length; ++i) {
      const int64_t row = static_cast<int64_t>(p) * input.length + i;
      const PixelSegment& seg = pairs[p].second;
      const auto& ep = replay.episodes()[seg.episode_id];
      replay.stack(seg.episode_id, seg.start + i - 1, expected.data());
      EXPECT_EQ(std::memcmp(input.second_stacks.data() + row * bytes, expected.data(), bytes), 0) << row;
      EXPECT_EQ(input.second_actions(row, 1), ep.action[(seg.start + i) * 2 + 1]) << row;
    }
    EXPECT_EQ(input.labels[p], pairs[p].label);
  }
}

TEST(PixelPreferencesTest, PebblePixelLearnsThePreferencesAndRelabels) {
  rl::FrameReplay replay = brightness_replay(20, false, 8);
  reward::PixelRewardModel model(model_config(), 9);
  Rng rng(10);
  PixelQuerySpec q = query_spec();
  q.shift = 0;  // PEBBLE-pixel's time_shift
  auto labelled = sample_pixel_pairs(replay, 256, q, rng);
  auto held_out = sample_pixel_pairs(replay, 64, q, rng);
  label_pixel_pairs(replay, q, labelled);
  label_pixel_pairs(replay, q, held_out);
  reward::PixelSegmentPairs held;
  gather_pixel_pairs(replay, q, held_out, held);
  const double before = model.member_loss(0, held).accuracy;
  const PebblePixelStats stats = train_pebble_pixel(model, replay, q, labelled, 40, 16, 0.97, rng);
  const double after = model.member_loss(0, held).accuracy;
  std::printf("[ pebble   ] %d passes, train accuracy %.3f; held-out %.3f before, %.3f after\n", stats.passes,
              stats.accuracy, before, after);
  EXPECT_GE(after, 0.8);  // measured 0.859 (from 0.500) on this machine
  EXPECT_GT(after, before + 0.15);
  // Relabel: every stored step gets the ensemble mean on (stack before its action, action).
  relabel_with_pixel_model(model, replay);
  const auto& ep = replay.episodes()[3];
  std::vector<uint8_t> stack(replay.frame_bytes() * 3);
  replay.stack(3, 6, stack.data());
  Matrix action(1, 2), r;
  action << ep.action[7 * 2], ep.action[7 * 2 + 1];
  model.predict(stack.data(), action, r);
  EXPECT_FLOAT_EQ(ep.reward[7], r(0, 0));
  EXPECT_EQ(ep.reward[0], 0.0f);
  q.shift = 2;
  EXPECT_THROW(train_pebble_pixel(model, replay, q, labelled, 1, 16, 0.97, rng), std::invalid_argument);
}

TEST(PixelPreferencesTest, AnEvictedEpisodeIsANamedError) {
  rl::FrameReplay replay = brightness_replay(3, false, 11, /*capacity=*/3 * kSteps);
  Rng rng(12);
  const PixelQuerySpec q = query_spec();
  auto pairs = sample_pixel_pairs(replay, 4, q, rng);
  label_pixel_pairs(replay, q, pairs);
  std::vector<uint8_t> frame(replay.frame_bytes(), 7);
  replay.start_episode(frame.data());  // pushes episode 0 out once the new one grows
  for (int t = 0; t < kSteps; ++t) replay.add(frame.data(), Eigen::Vector2f(0, 0), 0.0f, 0.0f);
  replay.end_episode();
  PixelPair old;
  old.first.episode_id = old.second.episode_id = 0;
  old.first.start = old.second.start = 1;
  old.label = 0;
  reward::PixelSegmentPairs input;
  EXPECT_THROW(gather_pixel_pairs(replay, q, {old}, input), std::runtime_error);
}

}  // namespace
}  // namespace surf
