// Episode store (query candidates) and the labelled / unlabelled pair stores.
#include <cstdio>
#include <fstream>
#include <iterator>
#include <set>

#include <gtest/gtest.h>

#include "surf/reward/episode_store.h"
#include "surf/reward/pair_store.h"
#include "surf/nn/serialize.h"

namespace surf::reward {
namespace {

// Step t of episode e has obs = (e, t), action = (-t), reward = 1000 e + t: every value identifies its origin.
void fill(EpisodeStore& store, int episodes, int steps, int first_id = 0) {
  for (int e = first_id; e < first_id + episodes; ++e)
    for (int t = 0; t < steps; ++t)
      store.add(Eigen::Vector2f(float(e), float(t)), Eigen::VectorXf::Constant(1, -float(t)), 1000.0f * e + t,
                t == steps - 1);
}

TEST(EpisodeStore, KeepsLastCompleteEpisodesFifo) {
  EpisodeStore store(2, 1, 3);
  fill(store, 5, 20);
  EXPECT_EQ(store.num_episodes(), 3);
  store.add(Eigen::Vector2f(99, 0), Eigen::VectorXf::Zero(1), 0.0f, false);  // in progress: not sampled
  EXPECT_EQ(store.in_progress_steps(), 1);
  Rng rng(4);
  SegmentPairs pairs = store.sample_pairs(200, 10, rng);
  ASSERT_EQ(pairs.size(), 200);
  std::set<int> episodes;
  for (int i = 0; i < 200; ++i) {
    for (const Matrix* m : {&pairs.first, &pairs.second}) episodes.insert(int((*m)(i * 10, 0)));
  }
  EXPECT_EQ(episodes, (std::set<int>{2, 3, 4}));
  // Origins name the episode over the store's life (two were evicted) and the start step of each segment.
  EXPECT_EQ(store.evicted(), 2);
  ASSERT_EQ(pairs.origins.size(), 200u);
  for (int i = 0; i < 200; ++i) {
    const PairOrigin& o = pairs.origins[i];
    EXPECT_EQ(o.episode_first, int64_t(pairs.first(i * 10, 0)));
    EXPECT_EQ(o.start_first, int64_t(pairs.first(i * 10, 1)));
    EXPECT_EQ(o.episode_second, int64_t(pairs.second(i * 10, 0)));
    EXPECT_EQ(o.start_second, int64_t(pairs.second(i * 10, 1)));
  }
  // select() and append() keep them; appending pairs without origins drops them all.
  SegmentPairs picked = pairs.select({5, 1});
  ASSERT_EQ(picked.origins.size(), 2u);
  EXPECT_EQ(picked.origins[0], pairs.origins[5]);
  picked.append(pairs.select({7}));
  ASSERT_EQ(picked.origins.size(), 3u);
  EXPECT_EQ(picked.origins[2], pairs.origins[7]);
  SegmentPairs anonymous = pairs.select({0});
  anonymous.origins.clear();
  picked.append(anonymous);
  EXPECT_TRUE(picked.origins.empty());
  picked.validate();
}

TEST(EpisodeStore, SegmentsAreContiguousWindowsWithReferenceOffsets) {
  EpisodeStore store(2, 1);
  fill(store, 2, 20);
  Rng rng(8);
  const int length = 5;
  SegmentPairs pairs = store.sample_pairs(4000, length, rng);
  pairs.validate();
  std::set<int> starts;
  bool same_episode_pair = false;
  for (int i = 0; i < pairs.size(); ++i) {
    for (int which = 0; which < 2; ++which) {
      const Matrix& f = which ? pairs.second : pairs.first;
      const Matrix& r = which ? pairs.reward_second : pairs.reward_first;
      const int e = int(f(i * length, 0)), start = int(f(i * length, 1));
      for (int t = 0; t < length; ++t) {
        ASSERT_EQ(f(i * length + t, 0), e);
        ASSERT_EQ(f(i * length + t, 1), start + t);
        ASSERT_EQ(f(i * length + t, 2), -(start + t));
        ASSERT_EQ(r(i, t), 1000.0f * e + start + t);
      }
      starts.insert(start);
    }
    same_episode_pair |= pairs.first(i * length, 0) == pairs.second(i * length, 0);
  }
  // Offsets cover {0 .. T - L - 1} = {0 .. 14}; T - L = 15 is never drawn.
  EXPECT_EQ(*starts.begin(), 0);
  EXPECT_EQ(*starts.rbegin(), 14);
  EXPECT_EQ(starts.size(), 15u);
  EXPECT_TRUE(same_episode_pair);  // with replacement, independent segments
}

TEST(EpisodeStore, ErrorsAndDeterminism) {
  EpisodeStore store(2, 1);
  Rng rng(1);
  EXPECT_THROW(store.sample_pairs(3, 5, rng), std::invalid_argument);  // nothing complete yet
  EXPECT_THROW(store.add(Eigen::Vector3f(0, 0, 0), Eigen::VectorXf::Zero(1), 0.0f, false), std::invalid_argument);
  EXPECT_THROW(store.add(Eigen::Vector2f(0, NAN), Eigen::VectorXf::Zero(1), 0.0f, false), std::invalid_argument);
  fill(store, 2, 10);
  EXPECT_THROW(store.sample_pairs(3, 10, rng), std::invalid_argument);  // needs >= L + 1 steps
  Rng a(5), b(5);
  SegmentPairs x = store.sample_pairs(7, 4, a), y = store.sample_pairs(7, 4, b);
  EXPECT_EQ(x.first, y.first);
  EXPECT_EQ(x.second, y.second);
}

TEST(EpisodeStore, LoadsVersionOneFilesWithoutTheEvictionCount) {
  // Version 1 (before the evicted count; e.g. the label-efficiency dataset cache) is still read.
  nn::BinaryWriter out;
  out.i64("obs_dim", 2);
  out.i64("action_dim", 1);
  out.i64("max_episodes", 4);
  out.u64("episodes", 2);
  const std::vector<float> features = {1, 2, 3, 4, 5, 6}, rewards = {0.5f, 0.25f};  // 2 steps of 3 features
  for (int k = 0; k < 2; ++k) {
    out.floats("features", features.data(), k == 0 ? features.size() : 0);
    out.floats("rewards", rewards.data(), k == 0 ? rewards.size() : 0);
  }
  const std::string path = ::testing::TempDir() + "/episodes_v1.ckpt";
  out.save(path, "episode_store", 1);
  EpisodeStore loaded(2, 1, 4);
  loaded.load(path);
  EXPECT_EQ(loaded.num_episodes(), 1);
  EXPECT_EQ(loaded.evicted(), 0);
  EXPECT_EQ(loaded.in_progress_steps(), 0);
  // Same episodes as a store filled step by step and saved in the current version: same content hash.
  EpisodeStore built(2, 1, 4);
  built.add(Eigen::Vector2f(1, 2), Eigen::VectorXf::Constant(1, 3), 0.5f, false);
  built.add(Eigen::Vector2f(4, 5), Eigen::VectorXf::Constant(1, 6), 0.25f, true);
  EXPECT_EQ(loaded.content_hash(), built.content_hash());
  std::remove(path.c_str());
}

TEST(EpisodeStore, ContentHashFollowsTheCompleteEpisodesOnly) {
  EpisodeStore a(2, 1, 4), b(2, 1, 4);
  fill(a, 3, 12);
  fill(b, 3, 12);
  EXPECT_EQ(a.content_hash(), b.content_hash());
  b.add(Eigen::Vector2f(7, 7), Eigen::VectorXf::Zero(1), 0.5f, false);  // in progress: not part of the content
  EXPECT_EQ(a.content_hash(), b.content_hash());
  EpisodeStore bigger(2, 1, 10);  // capacity is not content either
  fill(bigger, 3, 12);
  EXPECT_EQ(a.content_hash(), bigger.content_hash());
  EpisodeStore evicting(2, 1, 3);  // neither is the eviction count: episode -1 dropped, 0, 1, 2 remain
  fill(evicting, 4, 12, -1);
  EXPECT_EQ(evicting.evicted(), 1);
  EXPECT_EQ(a.content_hash(), evicting.content_hash());

  EpisodeStore reward(2, 1, 4), order(2, 1, 4);
  fill(reward, 2, 12);
  for (int t = 0; t < 12; ++t)  // the third episode with one reward changed
    reward.add(Eigen::Vector2f(2.0f, float(t)), Eigen::VectorXf::Constant(1, -float(t)), 2000.0f + t + (t == 5),
               t == 11);
  EXPECT_NE(a.content_hash(), reward.content_hash());
  fill(order, 1, 12, 1);  // the same episodes in another order
  fill(order, 1, 12, 0);
  fill(order, 1, 12, 2);
  EXPECT_NE(a.content_hash(), order.content_hash());
  EpisodeStore shorter(2, 1, 4);
  fill(shorter, 3, 11);
  EXPECT_NE(a.content_hash(), shorter.content_hash());

  const std::string path = ::testing::TempDir() + "/episodes_hash.ckpt";
  b.save(path);
  EpisodeStore loaded(2, 1, 4);
  loaded.load(path);
  EXPECT_EQ(loaded.content_hash(), a.content_hash());
  std::remove(path.c_str());
}

TEST(EpisodeStore, SaveLoadRoundTrip) {
  EpisodeStore store(2, 1, 4);
  fill(store, 3, 12);
  store.add(Eigen::Vector2f(7, 7), Eigen::VectorXf::Zero(1), 0.5f, false);
  const std::string path = ::testing::TempDir() + "/episodes.ckpt";
  store.save(path);
  EpisodeStore loaded(2, 1, 4);
  loaded.load(path);
  EXPECT_EQ(loaded.num_episodes(), 3);
  EXPECT_EQ(loaded.in_progress_steps(), 1);
  Rng a(3), b(3);
  EXPECT_EQ(store.sample_pairs(5, 4, a).first, loaded.sample_pairs(5, 4, b).first);
  EpisodeStore other(3, 1);
  EXPECT_THROW(other.load(path), std::invalid_argument);
  EXPECT_THROW(loaded.load(path + ".missing"), std::runtime_error);
  std::remove(path.c_str());
}

SegmentPairs numbered_pairs(int n, int length, int dim, float base) {
  SegmentPairs p(n, length, dim);
  for (int i = 0; i < n; ++i) {
    p.first.middleRows(i * length, length).setConstant(base + i);
    p.second.middleRows(i * length, length).setConstant(-(base + i));
    p.reward_first.row(i).setConstant(base + i);
    p.reward_second.row(i).setConstant(0.5f);
  }
  return p;
}

TEST(PairStore, LabelledRingOverwritesOldest) {
  PairStore store(3, 2, 4, true);
  store.add(numbered_pairs(3, 3, 2, 0), {0, 1, -1});
  EXPECT_EQ(store.size(), 3);
  store.add(numbered_pairs(3, 3, 2, 10), {1, 1, 0});
  EXPECT_EQ(store.size(), 4);
  EXPECT_EQ(store.total_added(), 6);
  // Slots: 0 <- pair 12, 1 <- pair 11... ring order: [10->slot3, 11->slot0, 12->slot1], slot 2 keeps pair 2.
  EXPECT_EQ(store.segment(3, 0)[0], 10.0f);
  EXPECT_EQ(store.segment(0, 0)[0], 11.0f);
  EXPECT_EQ(store.segment(1, 1)[0], -12.0f);
  EXPECT_EQ(store.segment(2, 0)[0], 2.0f);
  EXPECT_EQ(store.label(2), -1);
  EXPECT_EQ(store.label(1), 0);
  EXPECT_EQ(store.true_rewards(3, 0)[2], 10.0f);
  SegmentPairs got = store.get({2, 3});
  EXPECT_EQ(got.first(0, 0), 2.0f);
  EXPECT_EQ(got.second(3, 1), -10.0f);
  EXPECT_EQ(store.labels({2, 3}), (std::vector<int>{-1, 1}));
}

TEST(PairStore, AddLabelledDropsSkipsAndChecksInput) {
  using teacher::Preference;
  PairStore store(3, 2, 100, true);
  const int stored = store.add_labelled(numbered_pairs(4, 3, 2, 0),
                                        {Preference::kSkip, Preference::kSecond, Preference::kEqual, Preference::kSkip});
  EXPECT_EQ(stored, 2);
  EXPECT_EQ(store.label(0), 1);
  EXPECT_EQ(store.label(1), -1);
  EXPECT_EQ(store.segment(0, 0)[0], 1.0f);
  EXPECT_THROW(store.add(numbered_pairs(2, 3, 2, 0), {0}), std::invalid_argument);
  EXPECT_THROW(store.add(numbered_pairs(1, 3, 2, 0), {2}), std::invalid_argument);
  EXPECT_THROW(store.add(numbered_pairs(1, 4, 2, 0), {0}), std::invalid_argument);
  SegmentPairs bad = numbered_pairs(1, 3, 2, 0);
  bad.first(1, 1) = NAN;
  EXPECT_THROW(store.add(bad, {0}), std::invalid_argument);
  EXPECT_THROW(store.segment(5, 0), std::invalid_argument);
  PairStore unlabelled(3, 2, 100, false);
  EXPECT_THROW(unlabelled.add(numbered_pairs(1, 3, 2, 0), {0}), std::invalid_argument);
  unlabelled.add(numbered_pairs(2, 3, 2, 0));
  EXPECT_EQ(unlabelled.size(), 2);
  EXPECT_THROW(unlabelled.label(0), std::invalid_argument);
}

TEST(PairStore, StateFeaturesFlattenStatesOnly) {
  SegmentPairs p(2, 2, 3);
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 3; ++c) {
      p.first(r, c) = 10 * r + c;
      p.second(r, c) = 100 + 10 * r + c;
    }
  Matrix f = state_features(p, 2);
  ASSERT_EQ(f.rows(), 2);
  ASSERT_EQ(f.cols(), 8);
  // pair 1: first segment rows 2,3 -> (20,21,30,31), second (120,121,130,131); column 2 (action) dropped.
  Eigen::RowVectorXf expected(8);
  expected << 20, 21, 30, 31, 120, 121, 130, 131;
  EXPECT_EQ(Eigen::RowVectorXf(f.row(1)), expected);
  PairStore store(2, 3, 10, true);
  store.add(p, {0, 1});
  EXPECT_EQ(store.state_features(2), f);
}

TEST(PairStore, SaveLoadRoundTripAndMismatch) {
  PairStore store(3, 2, 5, true);
  store.add(numbered_pairs(7, 3, 2, 0), {0, 1, -1, 0, 1, 1, 0});
  const std::string path = ::testing::TempDir() + "/pairs.ckpt";
  store.save(path);
  PairStore loaded(3, 2, 5, true);
  loaded.load(path);
  EXPECT_EQ(loaded.size(), 5);
  EXPECT_EQ(loaded.total_added(), 7);
  for (int64_t i = 0; i < 5; ++i) {
    EXPECT_EQ(loaded.label(i), store.label(i));
    EXPECT_EQ(loaded.segment(i, 1)[4], store.segment(i, 1)[4]);
  }
  // A further add continues the ring where it was.
  store.add(numbered_pairs(1, 3, 2, 50), {1});
  loaded.add(numbered_pairs(1, 3, 2, 50), {1});
  EXPECT_EQ(loaded.segment(2, 0)[0], 50.0f);
  EXPECT_EQ(store.segment(2, 0)[0], 50.0f);
  PairStore unlabelled(3, 2, 5, false);
  EXPECT_THROW(unlabelled.load(path), std::invalid_argument);
  std::remove(path.c_str());
}

TEST(PairStore, CorruptOrTruncatedFileIsAnError) {
  PairStore store(3, 2, 5, true);
  store.add(numbered_pairs(2, 3, 2, 0), {0, 1});
  const std::string path = ::testing::TempDir() + "/pairs_corrupt.ckpt";
  store.save(path);
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), bytes.size() / 2);  // truncated
  }
  PairStore loaded(3, 2, 5, true);
  EXPECT_THROW(loaded.load(path), std::runtime_error);
  bytes[bytes.size() - 5] ^= 0x5a;  // one flipped byte: checksum mismatch
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), bytes.size());
  }
  EXPECT_THROW(loaded.load(path), std::runtime_error);
  EXPECT_EQ(loaded.size(), 0);  // a failed load leaves the store unchanged
  std::remove(path.c_str());
}

TEST(SegmentPairs, SelectAppendAndValidate) {
  SegmentPairs a = numbered_pairs(3, 2, 1, 0), b = numbered_pairs(2, 2, 1, 10);
  SegmentPairs picked = a.select({2, 0});
  EXPECT_EQ(picked.size(), 2);
  EXPECT_EQ(picked.first(0, 0), 2.0f);
  EXPECT_EQ(picked.reward_first(1, 1), 0.0f);
  EXPECT_THROW(a.select({3}), std::invalid_argument);
  SegmentPairs joined;
  joined.append(a);
  joined.append(b);
  EXPECT_EQ(joined.size(), 5);
  EXPECT_EQ(joined.first(8, 0), 11.0f);
  EXPECT_EQ(joined.reward_first(4, 0), 11.0f);
  joined.validate();
  EXPECT_THROW(joined.append(numbered_pairs(1, 3, 1, 0)), std::invalid_argument);
  joined.reward_second.resize(4, 2);
  EXPECT_THROW(joined.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace surf::reward
