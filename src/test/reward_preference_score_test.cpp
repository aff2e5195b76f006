// Held-out preference scoring: the pairs have a defined true order (ties redrawn), the accuracy is the fraction
// ordered as the true returns, and the correlation is the plain Pearson formula over both segments. Cross pairs
// take their first segment from one episode store and their second from another.
#include "surf/reward/preference_score.h"

#include <cmath>

#include <gtest/gtest.h>

namespace surf::reward {
namespace {

constexpr int kObs = 3, kAct = 1;

// Episodes whose per-step reward is 0 or 1 in blocks of 10 steps: equal segment returns are frequent.
EpisodeStore blocky_episodes(uint64_t seed, bool constant = false) {
  EpisodeStore store(kObs, kAct);
  Rng rng(seed);
  for (int e = 0; e < 6; ++e) {
    float r = 0.0f;
    for (int t = 0; t < 200; ++t) {
      if (t % 10 == 0 && !constant) r = rng.uniform() < 0.5 ? 0.0f : 1.0f;
      Eigen::VectorXf s(kObs);
      for (int i = 0; i < kObs; ++i) s(i) = float(rng.normal()) + r;
      store.add(s, Eigen::VectorXf::Constant(kAct, float(rng.uniform(-1, 1))), r, t == 199);
    }
  }
  return store;
}

// Episodes with one reward `level` at every step, and observations centred on it.
EpisodeStore level_episodes(uint64_t seed, float level) {
  EpisodeStore store(kObs, kAct);
  Rng rng(seed);
  for (int e = 0; e < 4; ++e) {
    for (int t = 0; t < 100; ++t) {
      Eigen::VectorXf s(kObs);
      for (int i = 0; i < kObs; ++i) s(i) = float(rng.normal()) + level;
      store.add(s, Eigen::VectorXf::Constant(kAct, float(rng.uniform(-1, 1))), level, t == 99);
    }
  }
  return store;
}

RewardEnsemble small_ensemble(uint64_t seed) {
  RewardEnsembleConfig c;
  c.obs_dim = kObs;
  c.action_dim = kAct;
  c.hidden = {16, 16};
  c.precision = nn::Precision::kFp32;
  Rng rng(seed);
  return RewardEnsemble(c, rng);
}

TEST(PreferenceScore, HeldOutPairsHaveADefinedTrueOrder) {
  const EpisodeStore store = blocky_episodes(1);
  Rng rng(2);
  const HeldOutPairs h = make_held_out_pairs(store, 500, 20, rng);
  ASSERT_EQ(h.pairs.size(), 500);
  ASSERT_EQ(h.second_better.size(), 500u);
  EXPECT_EQ(h.pairs.length, 20);
  int second = 0;
  for (int i = 0; i < 500; ++i) {
    const double r0 = h.pairs.reward_first.row(i).sum(), r1 = h.pairs.reward_second.row(i).sum();
    ASSERT_NE(r0, r1) << "pair " << i;
    ASSERT_EQ(h.second_better[i], r1 > r0 ? 1 : 0) << "pair " << i;
    second += h.second_better[i];
  }
  EXPECT_GT(second, 150);  // both orders occur
  EXPECT_LT(second, 350);
  // Same seed, same pairs.
  Rng again(2);
  EXPECT_EQ(make_held_out_pairs(store, 500, 20, again).pairs.first, h.pairs.first);
}

TEST(PreferenceScore, ConstantRewardsCannotGiveAnOrder) {
  const EpisodeStore store = blocky_episodes(1, /*constant=*/true);
  Rng rng(2);
  EXPECT_THROW(make_held_out_pairs(store, 10, 20, rng), std::invalid_argument);
  EXPECT_THROW(make_held_out_pairs(store, 0, 20, rng), std::invalid_argument);
}

TEST(PreferenceScore, AccuracyAndCorrelationFollowTheirDefinitions) {
  const EpisodeStore store = blocky_episodes(3);
  Rng rng(4);
  const HeldOutPairs h = make_held_out_pairs(store, 400, 20, rng);
  RewardEnsemble ensemble = small_ensemble(5);
  const PreferenceScore score = score_preferences(ensemble, h);
  EXPECT_EQ(score.pairs, 400);

  // By hand from the ensemble's per-step predictions.
  const Eigen::VectorXf p0 = ensemble.predict(h.pairs.first), p1 = ensemble.predict(h.pairs.second);
  int correct = 0;
  std::vector<double> predicted, truth;
  for (int i = 0; i < 400; ++i) {
    const double s0 = p0.segment(i * 20, 20).cast<double>().sum(), s1 = p1.segment(i * 20, 20).cast<double>().sum();
    correct += (s1 > s0) == (h.second_better[i] == 1);
    predicted.insert(predicted.end(), {s0, s1});
    truth.insert(truth.end(), {h.pairs.reward_first.row(i).cast<double>().sum(),
                               h.pairs.reward_second.row(i).cast<double>().sum()});
  }
  EXPECT_DOUBLE_EQ(score.accuracy, correct / 400.0);
  int predicted_second = 0, true_second = 0;
  for (int i = 0; i < 400; ++i) {
    predicted_second += p1.segment(i * 20, 20).cast<double>().sum() > p0.segment(i * 20, 20).cast<double>().sum();
    true_second += h.second_better[i];
  }
  EXPECT_DOUBLE_EQ(score.predicted_second, predicted_second / 400.0);
  EXPECT_DOUBLE_EQ(score.true_second, true_second / 400.0);
  const int n = static_cast<int>(predicted.size());
  double mp = 0, mt = 0;
  for (int k = 0; k < n; ++k) mp += predicted[k] / n, mt += truth[k] / n;
  double c = 0, vp = 0, vt = 0;
  for (int k = 0; k < n; ++k) {
    c += (predicted[k] - mp) * (truth[k] - mt);
    vp += (predicted[k] - mp) * (predicted[k] - mp);
    vt += (truth[k] - mt) * (truth[k] - mt);
  }
  EXPECT_NEAR(score.return_pearson, c / std::sqrt(vp * vt), 1e-9);
  EXPECT_LE(std::abs(score.return_pearson), 1.0);

  // Swapping the segments (and so the true order) of every pair changes nothing; inverting only the true
  // order gives the complement (no predicted ties with float sums of a random network).
  HeldOutPairs swapped = h;
  std::swap(swapped.pairs.first, swapped.pairs.second);
  std::swap(swapped.pairs.reward_first, swapped.pairs.reward_second);
  for (int& y : swapped.second_better) y = 1 - y;
  const PreferenceScore s = score_preferences(ensemble, swapped);
  EXPECT_DOUBLE_EQ(s.accuracy, score.accuracy);
  EXPECT_NEAR(s.return_pearson, score.return_pearson, 1e-9);
  HeldOutPairs inverted = h;
  for (int& y : inverted.second_better) y = 1 - y;
  EXPECT_NEAR(score_preferences(ensemble, inverted).accuracy, 1.0 - score.accuracy, 1e-12);
}

TEST(PreferenceScore, CrossPairsSetOneStoreAgainstTheOther) {
  const EpisodeStore low = level_episodes(1, 0.0f), high = level_episodes(2, 1.0f);
  Rng rng(3);
  const HeldOutPairs h = make_cross_pairs(low, high, 300, 20, rng);
  ASSERT_EQ(h.pairs.size(), 300);
  EXPECT_TRUE(h.pairs.origins.empty());
  h.pairs.validate();
  for (int i = 0; i < 300; ++i) ASSERT_EQ(h.second_better[i], 1) << "pair " << i;
  EXPECT_EQ(h.pairs.reward_first.sum(), 0.0f);
  EXPECT_EQ(h.pairs.reward_second.sum(), 300.0f * 20);
  // Features come from their own store: observations centred on 0 first, on 1 second.
  EXPECT_NEAR(h.pairs.first.leftCols(kObs).mean(), 0.0, 0.1);
  EXPECT_NEAR(h.pairs.second.leftCols(kObs).mean(), 1.0, 0.1);
  RewardEnsemble ensemble = small_ensemble(4);
  const PreferenceScore score = score_preferences(ensemble, h);
  EXPECT_EQ(score.true_second, 1.0);
  EXPECT_DOUBLE_EQ(score.accuracy, score.predicted_second);  // every true order is "second"
  // Same seed, same pairs; the other way round, the true order flips.
  Rng again(3);
  EXPECT_EQ(make_cross_pairs(low, high, 300, 20, again).pairs.second, h.pairs.second);
  Rng flipped(5);
  const HeldOutPairs back = make_cross_pairs(high, low, 100, 20, flipped);
  for (int y : back.second_better) ASSERT_EQ(y, 0);
  // Two mixed stores give both orders; one constant store against itself gives none.
  const EpisodeStore a = blocky_episodes(6), b = blocky_episodes(7);
  Rng mixed(8);
  const HeldOutPairs m = make_cross_pairs(a, b, 400, 20, mixed);
  int second = 0;
  for (int y : m.second_better) second += y;
  EXPECT_GT(second, 100);
  EXPECT_LT(second, 300);
  Rng same(9);
  EXPECT_THROW(make_cross_pairs(low, low, 10, 20, same), std::invalid_argument);
  EXPECT_THROW(make_cross_pairs(low, EpisodeStore(kObs + 1, kAct), 10, 20, same), std::invalid_argument);
}

TEST(PreferenceScore, PairsWithoutOneTrueOrderEachAreRefused) {
  const EpisodeStore store = blocky_episodes(6);
  Rng rng(7);
  HeldOutPairs h = make_held_out_pairs(store, 200, 20, rng);
  RewardEnsemble ensemble = small_ensemble(8);
  h.second_better.pop_back();
  EXPECT_THROW(score_preferences(ensemble, h), std::invalid_argument);
  EXPECT_THROW(score_preferences(ensemble, HeldOutPairs{}), std::invalid_argument);
}

}  // namespace
}  // namespace surf::reward
