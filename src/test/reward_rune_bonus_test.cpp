// RUNE's bonus on the reward side: the population std over the members' r_hat_i, with the mean bit-identical
// to the plain prediction (so r_hat is the same with the bonus on or off).
#include "surf/reward/reward_ensemble.h"

#include <cmath>

#include <gtest/gtest.h>

namespace surf::reward {
namespace {

RewardEnsembleConfig three_members() {
  RewardEnsembleConfig c;
  c.obs_dim = 4;
  c.action_dim = 2;
  c.members = 3;
  c.hidden = {16, 16};
  c.precision = nn::Precision::kFp32;
  c.predict_chunk = 8;  // several chunks below
  return c;
}

TEST(RuneBonus, EnsembleStdIsThePopulationStdOverMembers) {
  Rng init(4);
  RewardEnsemble ensemble(three_members(), init);
  Rng rng(2);
  Matrix features(21, 6);
  for (int64_t i = 0; i < features.size(); ++i) features.data()[i] = float(rng.normal());
  Eigen::VectorXf mean, spread;
  ensemble.predict_mean_std(features, mean, spread);
  const Eigen::VectorXf plain = ensemble.predict(features);
  for (int i = 0; i < 21; ++i) {
    EXPECT_EQ(mean(i), plain(i));  // bit for bit
    double m = 0.0, var = 0.0;
    double r[3];
    for (int k = 0; k < 3; ++k) r[k] = ensemble.member_rewards(k, features)(i), m += r[k] / 3.0;
    for (int k = 0; k < 3; ++k) var += (r[k] - m) * (r[k] - m) / 3.0;  // ddof 0
    EXPECT_NEAR(spread(i), std::sqrt(var), 1e-6);
    EXPECT_GE(spread(i), 0.0f);
    EXPECT_LE(spread(i), 1.0f);  // tanh outputs in (-1, 1)
  }
  // The array form (a replay buffer's relabel) writes the same.
  Matrix obs = features.leftCols(4), actions = features.rightCols(2);
  std::vector<float> rewards(21), bonus(21), rewards_only(21);
  ensemble.predict(obs.data(), actions.data(), 21, rewards.data(), bonus.data());
  ensemble.predict(obs.data(), actions.data(), 21, rewards_only.data());
  for (int i = 0; i < 21; ++i) {
    EXPECT_EQ(rewards[i], rewards_only[i]);
    EXPECT_EQ(bonus[i], spread(i));
  }
}

TEST(RuneBonus, OneMemberHasNoSpread) {
  RewardEnsembleConfig c = three_members();
  c.members = 1;
  Rng init(1);
  RewardEnsemble ensemble(c, init);
  Matrix features = Matrix::Ones(3, 6);
  Eigen::VectorXf mean, spread;
  ensemble.predict_mean_std(features, mean, spread);
  EXPECT_EQ(spread, Eigen::VectorXf::Zero(3));
}

}  // namespace
}  // namespace surf::reward
