// ppe.mdq_pool (docs/ppe.md §4): MDQ over every segment of the query pool D_cp, scored from D_m, instead of
// filtering ppe.candidates * b uniform pairs; and the episode store's accessors it is built on.
#include <gtest/gtest.h>

#include <set>

#include "surf/loop/ppe_coverage.h"
#include "surf/reward/episode_store.h"
#include "surf/reward/pair_store.h"

namespace surf {
namespace {

using nn::Matrix;

constexpr int kObs = 4, kAct = 3, kSteps = 40, kLength = 10;

// One episode of a behaviour: states near a fixed point, actions near `action` (the same in every step).
void add_episode(reward::EpisodeStore& store, float action, Rng& rng) {
  for (int t = 0; t < kSteps; ++t) {
    Eigen::VectorXf obs(kObs), act(kAct);
    for (int k = 0; k < kObs; ++k) obs(k) = 0.3f + static_cast<float>(rng.normal(0.0, 0.05));
    for (int k = 0; k < kAct; ++k) act(k) = action + static_cast<float>(rng.normal(0.0, 0.05));
    store.add(obs, act, static_cast<float>(t), t == kSteps - 1);
  }
}

ExperimentConfig ppe_config(bool pool) {
  std::vector<std::string> overrides = {"method=ppe", "precision=fp32", "ppe.hidden=[64, 64]", "ppe.lr=0.001",
                                        "ppe.candidates=2", "ppe.iterations=1000"};
  if (pool) overrides.push_back("ppe.mdq_pool=true");
  return load_experiment_config(SURF_CONFIG_DEFAULT, "smoke", overrides);
}

TEST(EpisodeStoreCut, CutPairsReproducesSampledPairsAndRefusesWhatIsNotStored) {
  reward::EpisodeStore store(kObs, kAct, 3);
  Rng rng(1);
  for (int e = 0; e < 5; ++e) add_episode(store, 0.1f * e, rng);  // episodes 0 and 1 are evicted
  ASSERT_EQ(store.evicted(), 2);
  const Matrix rows = store.episode_features(0);
  ASSERT_EQ(rows.rows(), kSteps);
  ASSERT_EQ(rows.cols(), kObs + kAct);
  EXPECT_NEAR(rows(5, kObs), 0.2f, 0.3f);  // episode 2's actions, near 0.2

  const reward::SegmentPairs sampled = store.sample_pairs(8, kLength, rng);
  const reward::SegmentPairs cut = store.cut_pairs(sampled.origins, kLength);
  EXPECT_EQ(cut.first, sampled.first);
  EXPECT_EQ(cut.second, sampled.second);
  EXPECT_EQ(cut.reward_first, sampled.reward_first);
  EXPECT_EQ(cut.reward_second, sampled.reward_second);
  EXPECT_EQ(cut.origins, sampled.origins);

  auto error = [&](reward::PairOrigin o, int length) -> std::string {
    try {
      store.cut_pairs({o}, length);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "no error";
  };
  EXPECT_NE(error({1, 0, 2, 0}, kLength).find("episode 1 is not stored"), std::string::npos);
  EXPECT_NE(error({2, 0, 5, 0}, kLength).find("episode 5 is not stored"), std::string::npos);
  EXPECT_NE(error({2, kSteps - kLength + 1, 3, 0}, kLength).find("does not fit"), std::string::npos);
  EXPECT_NE(error({2, -1, 3, 0}, kLength).find("does not fit"), std::string::npos);
  EXPECT_THROW(store.episode_features(3), std::invalid_argument);
}

TEST(MdqPool, NeedsMdq) {
  std::string message = "no error";
  try {
    load_experiment_config(SURF_CONFIG_DEFAULT, "smoke", {"method=qpa", "ppe.morse=true", "ppe.mdq_pool=true"});
  } catch (const std::invalid_argument& e) {
    message = e.what();
  }
  EXPECT_NE(message.find("ppe.mdq_pool"), std::string::npos) << message;
}

// A pool of 19 episodes of the labelled behaviour and one elsewhere. The candidate filter sees ppe.candidates * b
// uniform pairs (2 * 10 here: about two segments of the odd episode per round), so its uncovered pairs are mostly
// covered segments; over the whole pool, MDQ finds the odd episode's segments for most uncovered pairs. (With a
// looser fit, M 0.13 on covered steps after 200 iterations, the 570 covered segments' mass under P_out ∝ mean M
// outweighs the 30 odd ones and the pool helps little: measured 0.29 against 0.24.)
TEST(MdqPool, DrawsUncoveredPairsFromTheWholePool) {
  Rng data(2);
  reward::EpisodeStore labelled_source(kObs, kAct, 10);
  for (int e = 0; e < 10; ++e) add_episode(labelled_source, 0.5f, data);
  reward::EpisodeStore pool(kObs, kAct, 20);
  for (int e = 0; e < 20; ++e) add_episode(pool, e == 7 ? -0.5f : 0.5f, data);
  const int64_t odd_episode = pool.evicted() + 7;

  double uncovered_share[2] = {0, 0};
  for (bool use_pool : {false, true}) {
    const ExperimentConfig config = ppe_config(use_pool);
    PpeCoverage coverage(config, kObs, kAct, 3);
    reward::PairStore labelled(kLength, kObs + kAct, 100, true);
    Rng label_rng(4);
    labelled.add_labelled(labelled_source.sample_pairs(40, kLength, label_rng),
                          std::vector<teacher::Preference>(40, teacher::Preference::kFirst));
    coverage.train(labelled);
    ASSERT_TRUE(coverage.replaces_sampler());

    int uncovered = 0, segments = 0;
    std::set<std::pair<int64_t, int64_t>> asked;
    for (int round = 0; round < 20; ++round) {
      Rng rng(10 + round);
      const reward::SegmentPairs q = coverage.queries(pool, kLength, 10, rng);
      ASSERT_EQ(q.size(), 10);
      ASSERT_EQ(coverage.last_out_of_distribution(), 5);
      // The pairs are cut from the pool with their own rows (as cut_pairs would give them again).
      const reward::SegmentPairs again = pool.cut_pairs(q.origins, kLength);
      ASSERT_EQ(again.first, q.first);
      ASSERT_EQ(again.second, q.second);
      for (int i = 0; i < 5; ++i) {
        uncovered += (q.origins[i].episode_first == odd_episode) + (q.origins[i].episode_second == odd_episode);
        segments += 2;
      }
      if (round == 0)
        for (const auto& o : q.origins) {
          EXPECT_TRUE(asked.insert({o.episode_first, o.start_first}).second) << "a segment asked twice in a round";
          EXPECT_TRUE(asked.insert({o.episode_second, o.start_second}).second) << "a segment asked twice in a round";
        }
    }
    uncovered_share[use_pool] = static_cast<double>(uncovered) / segments;
  }
  // Measured: 0.27 and 0.80 (the net's M is 0.001 on the labelled behaviour, 1.000 on the odd episode).
  EXPECT_LT(uncovered_share[0], 0.4) << "the candidate filter holds about 2 odd segments of 40 per round";
  EXPECT_GT(uncovered_share[1], 0.7) << "the pool has " << kSteps - kLength << " odd segments per round";
}

}  // namespace
}  // namespace surf
