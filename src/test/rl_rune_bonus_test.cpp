// RUNE's bonus on the agent side: the replay buffer's second reward column (insertion, relabel, checkpoint) and
// its use in the critic target only: an update with weight beta on (r, r_int) is bit for bit the update on the
// reward r + beta r_int (which SAC uses in the critic target alone: the actor and alpha losses take no reward),
// and weight 0 ignores the column.
// GCC 12 reports a false -Wmaybe-uninitialized inside Eigen's AVX-512 kernels used below.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include "surf/rl/replay_buffer.h"
#include "surf/rl/sac.h"

namespace surf::rl {
namespace {

ReplayBuffer bonus_buffer(int n, bool with_bonus) {
  ReplayBuffer buffer(3, 2, n, with_bonus);
  Rng rng(8);
  for (int i = 0; i < n; ++i) {
    Eigen::VectorXf obs(3), next(3), action(2);
    for (int j = 0; j < 3; ++j) obs(j) = float(rng.normal()), next(j) = float(rng.normal());
    for (int j = 0; j < 2; ++j) action(j) = float(rng.uniform(-1, 1));
    const float reward = float(rng.normal()), bonus = float(rng.uniform(0, 1));
    buffer.add(obs, action, reward, next, false, false, with_bonus ? bonus : 0.0f);
  }
  return buffer;
}

std::vector<Matrix> values(Sac& agent) {
  std::vector<Matrix> out;
  for (Mlp* net : {&agent.actor(), &agent.critic1(), &agent.critic2(), &agent.target_critic1(),
                   &agent.target_critic2()})
    for (const nn::Parameter* p : net->parameters()) out.push_back(p->value());
  out.push_back(Matrix::Constant(1, 1, agent.log_alpha()));
  return out;
}

SacConfig tiny() {
  SacConfig c = SacConfig::small(3, 2);
  c.hidden = {16, 16};
  c.batch_size = 32;
  c.precision = nn::Precision::kFp32;
  return c;
}

TEST(RuneBonus, BufferColumnInsertionRelabelAndCheckpoint) {
  ReplayBuffer buffer = bonus_buffer(50, true);
  ASSERT_TRUE(buffer.has_bonus());
  EXPECT_EQ(buffer.bonuses().rows(), 50);
  Batch batch;
  Rng rng(1);
  buffer.sample(10, rng, batch);
  EXPECT_EQ(batch.bonus.rows(), 10);
  buffer.relabel_with_bonus(
      [](const Matrix& obs, const Matrix&, Matrix& reward, Matrix& bonus) {
        reward = obs.col(0);
        bonus = obs.col(1).cwiseAbs();
      },
      7);
  for (int i = 0; i < 50; ++i) {
    EXPECT_EQ(buffer.rewards()(i, 0), buffer.observations()(i, 0));
    EXPECT_EQ(buffer.bonuses()(i, 0), std::abs(buffer.observations()(i, 1)));
  }
  const std::string path = (std::filesystem::temp_directory_path() / "surf_rune_replay.ckpt").string();
  buffer.save(path);
  ReplayBuffer loaded(3, 2, 50, true);
  loaded.load(path);
  EXPECT_EQ(Matrix(loaded.bonuses()), Matrix(buffer.bonuses()));
  ReplayBuffer plain(3, 2, 50, false);
  EXPECT_THROW(plain.load(path), std::runtime_error);  // a bonus column where none is expected
  std::remove(path.c_str());

  // Without the column: no bonus in batches, a non-zero bonus is refused, relabel_with_bonus too.
  ReplayBuffer none = bonus_buffer(5, false);
  none.sample(4, rng, batch);
  EXPECT_EQ(batch.bonus.rows(), 0);
  const Eigen::VectorXf v = Eigen::VectorXf::Zero(3), a = Eigen::VectorXf::Zero(2);
  EXPECT_THROW(none.add(v, a, 0.0f, v, false, false, 0.5f), std::invalid_argument);
  EXPECT_THROW(none.relabel_with_bonus([](const Matrix&, const Matrix&, Matrix&, Matrix&) {}), std::invalid_argument);
}

TEST(RuneBonus, OnlyTheCriticTargetSeesItAsRPlusBetaTimesBonus) {
  const ReplayBuffer buffer = bonus_buffer(200, true);
  Batch batch;
  Rng rng(3);
  buffer.sample(32, rng, batch);
  const float beta = 0.05f;
  Batch shifted = batch;  // the bonus folded into the reward, no bonus column
  shifted.reward = batch.reward + beta * batch.bonus;
  shifted.bonus.resize(0, 1);
  Batch without = batch;
  without.bonus.resize(0, 1);

  Sac with_bonus(tiny(), 5), folded(tiny(), 5), beta_zero(tiny(), 5), plain(tiny(), 5);
  SacUpdateOptions rune;
  rune.bonus_weight = beta;
  for (int step = 0; step < 4; ++step) {
    const SacUpdateStats a = with_bonus.update_on_batch(batch, step, rune);
    const SacUpdateStats b = folded.update_on_batch(shifted, step);
    const SacUpdateStats c = beta_zero.update_on_batch(batch, step, SacUpdateOptions{});
    const SacUpdateStats d = plain.update_on_batch(without, step);
    EXPECT_EQ(a.critic_loss, b.critic_loss);
    EXPECT_EQ(a.mean_q, b.mean_q);
    EXPECT_EQ(a.actor_loss, b.actor_loss);
    EXPECT_EQ(c.critic_loss, d.critic_loss);  // beta 0: the bonus column is ignored
    if (step == 0) {
      // The first target differs by exactly beta * mean(bonus): same nets, same noise.
      EXPECT_NEAR(a.mean_q - c.mean_q, beta * batch.bonus.cast<double>().mean(), 1e-6);
      EXPECT_NE(a.critic_loss, c.critic_loss);
    }
  }
  EXPECT_EQ(values(with_bonus), values(folded));
  EXPECT_EQ(values(beta_zero), values(plain));
  EXPECT_NE(values(with_bonus), values(beta_zero));

  // No bonus in pre-training (with an intrinsic reward), and none without a column.
  IntrinsicReward entropy = [](const Matrix& obs, Matrix& r) { r = Matrix::Zero(obs.rows(), 1); };
  rune.intrinsic = &entropy;
  EXPECT_THROW(with_bonus.update_on_batch(batch, 5, rune), std::invalid_argument);
  rune.intrinsic = nullptr;
  EXPECT_THROW(with_bonus.update_on_batch(without, 5, rune), std::invalid_argument);
}

}  // namespace
}  // namespace surf::rl
