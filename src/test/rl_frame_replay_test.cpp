// FrameReplay: the stacking contract (left padding with the reset frame at the start, plain stacks mid-episode),
// frames stored once (memory accounting), n-step returns against a direct computation, sampling only complete
// episodes and never across a boundary, eviction, relabel, save/load byte for byte, determinism by seed.
#include "surf/rl/frame_replay.h"

#include <gtest/gtest.h>

#include <unistd.h>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <map>
#include <set>
#include <stdexcept>
#include <string>

namespace surf::rl {
namespace {

// Small frames keep the test fast; the memory test uses the real 3x84x84.
FrameReplayConfig small_config(int n_step = 1) {
  FrameReplayConfig c;
  c.channels = 3;
  c.height = 4;
  c.width = 5;
  c.action_dim = 2;
  c.frame_stack = 3;
  c.n_step = n_step;
  c.gamma = 0.9;
  c.capacity = 1000;
  c.episode_length_hint = 20;
  return c;
}

// A frame that says where it came from: byte 0 the entry, byte 1 the episode id, the rest a pattern of both.
std::vector<std::uint8_t> frame_of(size_t bytes, int episode, int entry) {
  std::vector<std::uint8_t> f(bytes);
  for (size_t i = 0; i < bytes; ++i) f[i] = static_cast<std::uint8_t>((episode * 31 + entry * 7 + i) % 251);
  f[0] = static_cast<std::uint8_t>(entry);
  f[1] = static_cast<std::uint8_t>(episode);
  return f;
}

float reward_of(int episode, int t) { return 0.01f * t + episode; }
float true_reward_of(int episode, int t) { return -0.5f * t + 2.0f * episode; }
Eigen::VectorXf action_of(int episode, int t, int dim = 2) {
  Eigen::VectorXf a = Eigen::VectorXf::Constant(dim, 0.25f);
  a[0] = t * 0.001f;
  a[1] = -episode * 0.1f;
  return a;
}

// Adds an episode of `steps` steps with the frames, actions and rewards above (discount 1 unless given).
void add_episode(FrameReplay& replay, int episode, int steps, bool end = true,
                 const std::vector<float>& discounts = {}) {
  const size_t bytes = replay.frame_bytes();
  replay.start_episode(frame_of(bytes, episode, 0).data());
  for (int t = 1; t <= steps; ++t)
    replay.add(frame_of(bytes, episode, t).data(), action_of(episode, t, replay.config().action_dim), reward_of(episode, t),
               true_reward_of(episode, t), discounts.empty() ? 1.0f : discounts[t - 1]);
  if (end) replay.end_episode();
}

// The entries whose frames make up row `row` of a batched stack (byte 0 of each frame), and the episode (byte 1).
std::vector<int> entries_in(const std::vector<std::uint8_t>& stacks, const FrameReplay& replay, int row,
                            std::set<int>* episodes = nullptr) {
  const size_t fb = replay.frame_bytes();
  const int k = replay.config().frame_stack;
  std::vector<int> entries;
  for (int i = 0; i < k; ++i) {
    const std::uint8_t* f = stacks.data() + (static_cast<size_t>(row) * k + i) * fb;
    entries.push_back(f[0]);
    if (episodes != nullptr) episodes->insert(f[1]);
    // The whole frame, not just its tag, is the stored one.
    const auto expected = frame_of(fb, f[1], f[0]);
    EXPECT_TRUE(std::equal(expected.begin(), expected.end(), f)) << "row " << row << " frame " << i;
  }
  return entries;
}

std::string temp_path(const std::string& name) {
  return "/tmp/surf_frame_replay_test_" + std::to_string(getpid()) + "_" + name;
}

std::string file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(FrameReplay, StacksAreLeftPaddedWithTheResetFrameAtTheStartAndPlainMidEpisode) {
  FrameReplay replay(small_config(1));
  add_episode(replay, 0, 10);
  FrameBatch b;
  replay.gather({{0, 1}, {0, 2}, {0, 3}, {0, 4}, {0, 10}}, b);
  ASSERT_EQ(b.size, 5);
  ASSERT_EQ(b.obs.size(), 5u * 3 * replay.frame_bytes());
  // obs = frames t-3..t-1 (clamped at 0), next_obs = frames t-2..t (n = 1).
  EXPECT_EQ(entries_in(b.obs, replay, 0), (std::vector<int>{0, 0, 0}));
  EXPECT_EQ(entries_in(b.next_obs, replay, 0), (std::vector<int>{0, 0, 1}));
  EXPECT_EQ(entries_in(b.obs, replay, 1), (std::vector<int>{0, 0, 1}));
  EXPECT_EQ(entries_in(b.next_obs, replay, 1), (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(entries_in(b.obs, replay, 2), (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(entries_in(b.obs, replay, 3), (std::vector<int>{1, 2, 3}));
  EXPECT_EQ(entries_in(b.next_obs, replay, 3), (std::vector<int>{2, 3, 4}));
  EXPECT_EQ(entries_in(b.obs, replay, 4), (std::vector<int>{7, 8, 9}));
  EXPECT_EQ(entries_in(b.next_obs, replay, 4), (std::vector<int>{8, 9, 10}));
  for (int row = 0; row < 5; ++row) {
    EXPECT_EQ(b.action(row, 0), action_of(0, b.t[row])[0]);
    EXPECT_EQ(b.action(row, 1), action_of(0, b.t[row])[1]);
    EXPECT_EQ(b.episode_id[row], 0u);
  }
  // n = 3: next_obs is the stack after action t+2.
  FrameReplay three(small_config(3));
  add_episode(three, 0, 10);
  three.gather({{0, 1}, {0, 5}, {0, 8}}, b);
  EXPECT_EQ(entries_in(b.next_obs, three, 0), (std::vector<int>{1, 2, 3}));
  EXPECT_EQ(entries_in(b.obs, three, 1), (std::vector<int>{2, 3, 4}));
  EXPECT_EQ(entries_in(b.next_obs, three, 1), (std::vector<int>{5, 6, 7}));
  EXPECT_EQ(entries_in(b.next_obs, three, 2), (std::vector<int>{8, 9, 10}));
  // t = 9 would need rewards beyond the episode's end.
  EXPECT_THROW(three.gather({{0, 9}}, b), std::invalid_argument);
  EXPECT_THROW(three.gather({{0, 0}}, b), std::invalid_argument);
}

TEST(FrameReplay, EachFrameIsStoredOnce) {
  FrameReplayConfig c;  // 3x84x84, stack 3
  c.action_dim = 6;
  c.capacity = 10'000;
  c.episode_length_hint = 50;
  FrameReplay replay(c);
  EXPECT_EQ(replay.frame_bytes(), 21168u);
  EXPECT_EQ(FrameReplay::bytes_per_entry(3, 84, 84, 6), 21204u);
  EXPECT_EQ(FrameReplay::bytes_per_entry(3, 84, 84, 12), 21228u);
  for (int e = 0; e < 3; ++e) add_episode(replay, e, 50);
  EXPECT_EQ(replay.size(), 150);
  EXPECT_EQ(replay.frames(), 153);  // one frame per step plus each reset frame, not k per step
  EXPECT_EQ(replay.memory_bytes(), 153u * 21204u);
  size_t frame_bytes = 0;
  for (const auto& e : replay.episodes()) frame_bytes += e.frames.capacity();
  EXPECT_EQ(frame_bytes, 153u * 21168u);
  // A shorter episode (ended early) gives its unused reservation back.
  add_episode(replay, 3, 7);
  EXPECT_EQ(replay.memory_bytes(), (153u + 8u) * 21204u);
}

TEST(FrameReplay, NStepReturnAndDiscountMatchADirectComputation) {
  const int n = 3;
  const double gamma = 0.9;
  FrameReplay replay(small_config(n));
  const int steps = 12;
  std::vector<float> discounts(steps, 1.0f);
  discounts[6] = 0.5f;  // a non-unit env discount somewhere (the DMC tasks have none; the formula allows it)
  add_episode(replay, 1, steps, true, discounts);
  for (int t = 1; t <= steps - n + 1; ++t) {
    FrameBatch b;
    replay.gather({{0, t}}, b);
    double ret = 0, true_ret = 0, d = 1;
    for (int i = 0; i < n; ++i) {
      ret += d * reward_of(1, t + i);
      true_ret += d * true_reward_of(1, t + i);
      d *= gamma * discounts[t + i - 1];
    }
    EXPECT_NEAR(b.reward(0, 0), ret, 1e-5) << "t " << t;
    EXPECT_NEAR(b.true_reward(0, 0), true_ret, 1e-5) << "t " << t;
    EXPECT_NEAR(b.discount(0, 0), d, 1e-6) << "t " << t;
    if (t + n - 1 < 7) {  // the spec's form while all discounts are 1
      EXPECT_NEAR(b.reward(0, 0), reward_of(1, t) + 0.9 * reward_of(1, t + 1) + 0.81 * reward_of(1, t + 2), 1e-5);
      EXPECT_NEAR(b.discount(0, 0), 0.729, 1e-6);
    }
  }
}

TEST(FrameReplay, SamplesOnlyCompleteEpisodesAndNeverCrossesABoundary) {
  const int n = 3;
  FrameReplay replay(small_config(n));
  FrameBatch b;
  Rng rng(5);
  add_episode(replay, 0, 20, false);
  EXPECT_THROW(replay.sample(8, rng, b), std::logic_error) << "only an open episode";
  replay.end_episode();
  add_episode(replay, 1, 2);    // shorter than n: never sampled
  add_episode(replay, 2, 200);  // long: uniform over episodes, not steps
  add_episode(replay, 3, 30, false);  // open: never sampled
  EXPECT_EQ(replay.complete_episodes(), 3u);
  std::map<uint64_t, int> per_episode;
  replay.sample(4000, rng, b);
  for (int row = 0; row < b.size; ++row) {
    ++per_episode[b.episode_id[row]];
    const int t = b.t[row];
    const int steps = b.episode_id[row] == 0 ? 20 : 200;
    ASSERT_TRUE(t >= 1 && t <= steps - n + 1) << "t " << t;
    std::set<int> eps;
    const auto obs = entries_in(b.obs, replay, row, &eps);
    const auto next = entries_in(b.next_obs, replay, row, &eps);
    ASSERT_EQ(eps.size(), 1u) << "a stack mixes episodes";
    ASSERT_EQ(*eps.begin(), static_cast<int>(b.episode_id[row]));
    EXPECT_EQ(obs.back(), t - 1);
    EXPECT_EQ(next.back(), t + n - 1);
  }
  EXPECT_EQ(per_episode.count(1), 0u);
  EXPECT_EQ(per_episode.count(3), 0u);
  // Uniform over the two eligible episodes although one is 10x longer: 2000 each, sd ~32.
  EXPECT_NEAR(per_episode[0], 2000, 200);
  EXPECT_NEAR(per_episode[2], 2000, 200);
}

TEST(FrameReplay, SamplingIsDeterministicBySeed) {
  FrameReplay replay(small_config(3));
  for (int e = 0; e < 4; ++e) add_episode(replay, e, 15 + e);
  FrameBatch a, b, c;
  Rng r1(11), r2(11), r3(12);
  replay.sample(64, r1, a);
  replay.sample(64, r2, b);
  replay.sample(64, r3, c);
  EXPECT_EQ(a.obs, b.obs);
  EXPECT_EQ(a.next_obs, b.next_obs);
  EXPECT_EQ(a.t, b.t);
  EXPECT_EQ(a.episode_id, b.episode_id);
  EXPECT_TRUE(a.reward == b.reward && a.action == b.action && a.discount == b.discount);
  EXPECT_NE(a.t, c.t) << "another seed should draw other samples";
}

// QPA's hybrid replay (docs/pixels.md): the uniform rows are sample()'s draws, the recent rows come only from the
// latest n complete episodes (never the open one), uniformly among them; the split is exact.
TEST(FrameReplay, HybridSamplesDrawTheRecentRowsFromTheLatestCompleteEpisodes) {
  FrameReplay replay(small_config());
  for (int e = 0; e < 6; ++e) add_episode(replay, e, 12);
  add_episode(replay, 6, 12, /*end=*/false);  // open: never sampled
  FrameBatch hybrid, uniform;
  Rng r1(5), r2(5);
  replay.sample_hybrid(300, 0, 2, r1, hybrid);
  replay.sample(300, r2, uniform);
  EXPECT_EQ(hybrid.episode_id, uniform.episode_id) << "no recent rows: sample()'s draws";
  EXPECT_EQ(hybrid.t, uniform.t);
  Rng r3(7);
  replay.sample_hybrid(40, 4000, 2, r3, hybrid);
  ASSERT_EQ(hybrid.size, 4040);
  std::map<uint64_t, int> recent;
  for (int i = 40; i < hybrid.size; ++i) ++recent[hybrid.episode_id[i]];
  ASSERT_EQ(recent.size(), 2u) << "the latest 2 complete episodes only";
  EXPECT_NEAR(recent[4], 2000, 200);
  EXPECT_NEAR(recent[5], 2000, 200);
  std::set<uint64_t> uniform_ids(hybrid.episode_id.begin(), hybrid.episode_id.begin() + 40);
  EXPECT_GT(uniform_ids.size(), 2u) << "the uniform rows span the whole buffer";
  EXPECT_EQ(uniform_ids.count(6), 0u);
  replay.sample_hybrid(0, 500, 100, r3, hybrid);  // n beyond the complete episodes: all of them
  EXPECT_EQ(std::set<uint64_t>(hybrid.episode_id.begin(), hybrid.episode_id.end()).size(), 6u);
  EXPECT_THROW(replay.sample_hybrid(0, 0, 2, r3, hybrid), std::invalid_argument);
  EXPECT_THROW(replay.sample_hybrid(-1, 5, 2, r3, hybrid), std::invalid_argument);
  EXPECT_THROW(replay.sample_hybrid(5, 5, 0, r3, hybrid), std::invalid_argument);
  FrameReplay empty(small_config());
  EXPECT_THROW(empty.sample_hybrid(5, 5, 2, r3, hybrid), std::logic_error);
}

TEST(FrameReplay, EvictsTheOldestEpisodesBeyondTheCapacity) {
  FrameReplayConfig c = small_config(1);
  c.capacity = 25;
  FrameReplay replay(c);
  add_episode(replay, 0, 10);
  add_episode(replay, 1, 10);
  EXPECT_EQ(replay.size(), 20);
  add_episode(replay, 2, 4, false);
  EXPECT_EQ(replay.size(), 24);
  EXPECT_EQ(replay.episodes().front().id, 0u);
  replay.add(frame_of(replay.frame_bytes(), 2, 5).data(), action_of(2, 5), 0, 0);
  replay.add(frame_of(replay.frame_bytes(), 2, 6).data(), action_of(2, 6), 0, 0);  // 26 > 25: episode 0 goes
  EXPECT_EQ(replay.size(), 16);
  ASSERT_EQ(replay.episodes().size(), 2u);
  EXPECT_EQ(replay.episodes().front().id, 1u);
  EXPECT_EQ(replay.episodes().back().id, 2u);
  EXPECT_EQ(replay.frames(), 16 + 2);
  // The open episode is never evicted; alone beyond the capacity it is an error.
  for (int t = 7; t <= 25; ++t) replay.add(frame_of(replay.frame_bytes(), 2, t).data(), action_of(2, t), 0, 0);
  EXPECT_EQ(replay.episodes().size(), 1u);
  EXPECT_EQ(replay.size(), 25);
  EXPECT_THROW(replay.add(frame_of(replay.frame_bytes(), 2, 26).data(), action_of(2, 26), 0, 0),
               std::invalid_argument);
  EXPECT_EQ(replay.size(), 25);
}

TEST(FrameReplay, BadUseIsAnError) {
  FrameReplayConfig c = small_config(1);
  c.action_dim = 0;
  EXPECT_THROW(FrameReplay{c}, std::invalid_argument);
  c = small_config(1);
  c.gamma = 1.5;
  EXPECT_THROW(FrameReplay{c}, std::invalid_argument);
  FrameReplay replay(small_config(1));
  const auto f = frame_of(replay.frame_bytes(), 0, 0);
  EXPECT_THROW(replay.add(f.data(), action_of(0, 1), 0, 0), std::logic_error);
  EXPECT_THROW(replay.end_episode(), std::logic_error);
  replay.start_episode(f.data());
  EXPECT_THROW(replay.start_episode(f.data()), std::logic_error);
  EXPECT_THROW(replay.add(f.data(), Eigen::VectorXf::Zero(3), 0, 0), std::invalid_argument);
  EXPECT_THROW(replay.add(f.data(), action_of(0, 1), std::nanf(""), 0), std::invalid_argument);
  EXPECT_EQ(replay.size(), 0);
}

TEST(FrameReplay, RelabelGivesEveryStepTheStackBeforeItsActionAndTheAction) {
  FrameReplay replay(small_config(1));
  add_episode(replay, 0, 9);
  add_episode(replay, 1, 13);
  add_episode(replay, 2, 5, false);  // the open episode is relabelled too
  int calls = 0, rows = 0;
  const size_t stack_bytes = 3 * replay.frame_bytes();
  replay.relabel(
      [&](const std::uint8_t* stacks, int n, const Matrix& action, Matrix& reward) {
        ++calls;
        rows += n;
        EXPECT_LE(n, 4);
        EXPECT_EQ(action.rows(), n);
        reward.resize(n, 1);
        for (int i = 0; i < n; ++i) {
          const std::uint8_t* s = stacks + i * stack_bytes;
          // Tag: oldest entry, newest entry, episode, and the action's first entry.
          reward(i, 0) = 1000.0f * s[1] + 100.0f * s[0] + s[2 * replay.frame_bytes()] + action(i, 0);
        }
      },
      4);
  EXPECT_EQ(rows, 9 + 13 + 5);
  EXPECT_EQ(calls, (rows + 3) / 4);
  for (const auto& e : replay.episodes()) {
    EXPECT_EQ(e.reward[0], 0.0f);
    for (int t = 1; t <= e.steps(); ++t) {
      const float expected = 1000.0f * e.id + 100.0f * std::max(0, t - 3) + (t - 1) + action_of(e.id, t)[0];
      EXPECT_EQ(e.reward[t], expected) << "episode " << e.id << " t " << t;
      EXPECT_EQ(e.true_reward[t], true_reward_of(e.id, t)) << "the true reward is not touched";
    }
  }
  // A result of the wrong shape is an error.
  EXPECT_THROW(replay.relabel([](const std::uint8_t*, int n, const Matrix&, Matrix& r) { r.resize(n + 1, 1); }),
               std::invalid_argument);
}

// The index and every frames file, in order.
std::vector<std::string> checkpoint_bytes(const std::string& path) {
  std::vector<std::string> files{file_bytes(path)};
  for (size_t k = 0;; ++k) {
    const std::string name = FrameReplay::frames_file(path, k);
    if (!std::ifstream(name)) break;
    files.push_back(file_bytes(name));
  }
  return files;
}

void remove_checkpoint(const std::string& path) {
  std::remove(path.c_str());
  for (size_t k = 0; k < 100; ++k) std::remove(FrameReplay::frames_file(path, k).c_str());
}

TEST(FrameReplay, SaveLoadRoundTripIsByteIdentical) {
  FrameReplayConfig c = small_config(3);
  c.capacity = 90;
  FrameReplay replay(c);
  for (int e = 0; e < 24; ++e) add_episode(replay, e, 3 + e % 3);  // evictions happen: ids do not start at 0
  add_episode(replay, 24, 6, false);
  ASSERT_GT(replay.episodes().front().id, 0u);
  ASSERT_GT(replay.episodes().size(), 2 * FrameReplay::kEpisodesPerFramesFile) << "several frames files";
  const std::string first = temp_path("first"), second = temp_path("second");
  replay.save(first);
  EXPECT_EQ(checkpoint_bytes(first).size(), 1 + (replay.episodes().size() + 7) / 8);

  FrameReplay loaded(c);
  loaded.load(first);
  EXPECT_EQ(loaded.size(), replay.size());
  EXPECT_EQ(loaded.frames(), replay.frames());
  EXPECT_TRUE(loaded.episode_open());
  loaded.save(second);
  EXPECT_EQ(checkpoint_bytes(first), checkpoint_bytes(second));
  FrameBatch a, b;
  Rng r1(3), r2(3);
  replay.sample(32, r1, a);
  loaded.sample(32, r2, b);
  EXPECT_EQ(a.obs, b.obs);
  EXPECT_EQ(a.next_obs, b.next_obs);
  EXPECT_TRUE(a.reward == b.reward && a.discount == b.discount && a.action == b.action);
  // Both continue the open episode and new episode ids alike.
  for (FrameReplay* r : {&replay, &loaded}) {
    r->add(frame_of(r->frame_bytes(), 24, 7).data(), action_of(24, 7), 1, 1);
    r->end_episode();
    add_episode(*r, 25, 3);
  }
  replay.save(first);
  loaded.save(second);
  EXPECT_EQ(checkpoint_bytes(first), checkpoint_bytes(second));

  // Mismatched files are clear errors and leave the buffer as it was.
  FrameReplayConfig other = c;
  other.width = 6;
  FrameReplay wrong_geometry(other);
  try {
    wrong_geometry.load(first);
    FAIL() << "loaded frames of another size";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("3x4x5"), std::string::npos) << e.what();
  }
  other = c;
  other.capacity = 20;
  FrameReplay too_small(other);
  add_episode(too_small, 9, 4);
  EXPECT_THROW(too_small.load(first), std::runtime_error);
  EXPECT_EQ(too_small.size(), 4);
  const std::string bytes = file_bytes(first);
  const std::string truncated = temp_path("truncated");
  std::ofstream(truncated, std::ios::binary) << bytes.substr(0, bytes.size() - 100);
  EXPECT_THROW(loaded.load(truncated), std::runtime_error);
  // A frames file of another save (same ids, other pictures), and a missing one.
  FrameReplay foreign(c);
  for (int e = 0; e < 26; ++e) add_episode(foreign, e + 100, 3 + e % 3);
  foreign.save(second);
  const std::string kept = temp_path("kept");
  std::rename(FrameReplay::frames_file(first, 1).c_str(), kept.c_str());
  std::rename(FrameReplay::frames_file(second, 1).c_str(), FrameReplay::frames_file(first, 1).c_str());
  try {
    loaded.load(first);
    FAIL() << "loaded a frames file of another save";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("frames1"), std::string::npos) << e.what();
  }
  std::remove(FrameReplay::frames_file(first, 1).c_str());
  try {
    loaded.load(first);
    FAIL() << "loaded without a frames file";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(".frames1"), std::string::npos) << e.what();
  }
  // None of that changed the buffer; with its own file back, the checkpoint loads again.
  EXPECT_EQ(loaded.size(), replay.size());
  std::rename(kept.c_str(), FrameReplay::frames_file(first, 1).c_str());
  FrameReplay again(c);
  again.load(first);
  again.save(second);
  EXPECT_EQ(checkpoint_bytes(first), checkpoint_bytes(second));
  EXPECT_EQ(loaded.size(), replay.size());
  EXPECT_EQ(loaded.episodes().back().id, replay.episodes().back().id);
  remove_checkpoint(first);
  remove_checkpoint(second);
  std::remove(truncated.c_str());
}

}  // namespace
}  // namespace surf::rl
