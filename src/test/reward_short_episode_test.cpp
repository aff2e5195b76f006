// Episodes shorter than a segment (a physics divergence ends an episode early): the episode store keeps them
// (their steps are real transitions) but never cuts a segment from them, and later query rounds go on.
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "surf/reward/episode_store.h"

namespace surf::reward {
namespace {

// Step t of episode e has obs = (e, t), action = (-t), reward = 1000 e + t.
void add_episode(EpisodeStore& store, int id, int steps) {
  for (int t = 0; t < steps; ++t)
    store.add(Eigen::Vector2f(float(id), float(t)), Eigen::VectorXf::Constant(1, -float(t)), 1000.0f * id + t,
              t == steps - 1);
}

TEST(EpisodeStoreShortEpisodes, AShortEpisodeIsSkippedNotFatal) {
  EpisodeStore store(2, 1);
  add_episode(store, 0, 30);
  add_episode(store, 1, 4);  // diverged after 4 steps: shorter than a segment of 10
  add_episode(store, 2, 30);
  add_episode(store, 3, 10);  // exactly L steps: still too short (offsets are drawn in {0 .. T - L - 1})
  EXPECT_EQ(store.sampleable_episodes(10), 2);
  EXPECT_EQ(store.sampleable_episodes(3), 4);
  Rng rng(3);
  SegmentPairs pairs = store.sample_pairs(500, 10, rng);
  pairs.validate();
  std::set<int64_t> used;
  for (int i = 0; i < pairs.size(); ++i) {
    used.insert(pairs.origins[i].episode_first);
    used.insert(pairs.origins[i].episode_second);
    // The origin names the stored episode the rows come from.
    EXPECT_EQ(pairs.origins[i].episode_first, int64_t(pairs.first(i * 10, 0)));
    EXPECT_EQ(pairs.origins[i].episode_second, int64_t(pairs.second(i * 10, 0)));
    EXPECT_LE(pairs.origins[i].start_first, 30 - 10 - 1);
  }
  EXPECT_EQ(used, (std::set<int64_t>{0, 2}));
  // Segments short enough for every episode draw from all of them again.
  Rng short_rng(3);
  SegmentPairs short_pairs = store.sample_pairs(500, 3, short_rng);
  std::set<int64_t> all;
  for (const PairOrigin& o : short_pairs.origins) all.insert(o.episode_first);
  EXPECT_EQ(all, (std::set<int64_t>{0, 1, 2, 3}));
}

TEST(EpisodeStoreShortEpisodes, WithEveryEpisodeLongEnoughTheDrawsAreTheReferences) {
  // get_queries(): n episode indices uniform in {0 .. N-1}, then n offsets in {0 .. T - L - 1}, second then first.
  EpisodeStore store(2, 1);
  for (int e = 0; e < 4; ++e) add_episode(store, e, 25 + e);
  Rng rng(11), expected(11);
  const int n = 40, length = 7;
  SegmentPairs pairs = store.sample_pairs(n, length, rng);
  for (int which = 1; which >= 0; --which) {
    std::vector<int> episode(n);
    for (int i = 0; i < n; ++i) episode[i] = static_cast<int>(expected.integer(0, 3));
    for (int i = 0; i < n; ++i) {
      const int start = static_cast<int>(expected.integer(0, 25 + episode[i] - length - 1));
      const PairOrigin& o = pairs.origins[i];
      EXPECT_EQ(which == 1 ? o.episode_second : o.episode_first, episode[i]);
      EXPECT_EQ(which == 1 ? o.start_second : o.start_first, start);
    }
  }
}

TEST(EpisodeStoreShortEpisodes, OnlyShortEpisodesIsAClearError) {
  EpisodeStore store(2, 1);
  add_episode(store, 0, 5);
  add_episode(store, 1, 8);
  Rng rng(1);
  try {
    store.sample_pairs(3, 10, rng);
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("2 complete episode"), std::string::npos) << what;
    EXPECT_NE(what.find("11"), std::string::npos) << what;  // the length needed
  }
  add_episode(store, 2, 11);  // one long enough: sampling works again
  EXPECT_EQ(store.sample_pairs(3, 10, rng).size(), 3);
}

TEST(EpisodeStoreShortEpisodes, ShortEpisodesSurviveSaveAndLoad) {
  EpisodeStore store(2, 1);
  add_episode(store, 0, 30);
  add_episode(store, 1, 2);
  const std::string path = ::testing::TempDir() + "/short_episodes.ckpt";
  store.save(path);
  EpisodeStore loaded(2, 1);
  loaded.load(path);
  EXPECT_EQ(loaded.content_hash(), store.content_hash());
  Rng a(9), b(9);
  EXPECT_EQ(store.sample_pairs(20, 10, a).first, loaded.sample_pairs(20, 10, b).first);
}

}  // namespace
}  // namespace surf::reward
