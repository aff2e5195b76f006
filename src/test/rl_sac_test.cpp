// SAC agent: determinism, update schedule, critic reset, intrinsic reward, actions, checkpoints.
// GCC 12 reports a false -Wmaybe-uninitialized inside Eigen's AVX-512 kernels used below.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <gtest/gtest.h>

#include <cstdio>

#include "surf/rl/parallel_pair.h"
#include "rl/sac_overlapped_update.h"
#include "surf/nn/threading.h"
#include "surf/rl/sac.h"

namespace surf::rl {
namespace {

SacConfig tiny_config(nn::Precision precision = nn::Precision::kFp32) {
  SacConfig c = SacConfig::small(5, 2);
  c.hidden = {32, 32};
  c.batch_size = 64;
  c.precision = precision;
  return c;
}

ReplayBuffer random_buffer(int n, uint64_t seed) {
  ReplayBuffer buffer(5, 2, n);
  Rng rng(seed);
  for (int i = 0; i < n; ++i) {
    Eigen::VectorXf obs(5), next(5), action(2);
    for (int j = 0; j < 5; ++j)
      obs(j) = static_cast<float>(rng.normal()), next(j) = static_cast<float>(rng.normal());
    for (int j = 0; j < 2; ++j) action(j) = static_cast<float>(rng.uniform(-1, 1));
    buffer.add(obs, action, static_cast<float>(rng.normal()), next, false, false);
  }
  return buffer;
}

std::vector<Matrix> all_values(Sac& agent) {
  std::vector<Matrix> out;
  for (Mlp* net : {&agent.actor(), &agent.critic1(), &agent.critic2(), &agent.target_critic1(),
                   &agent.target_critic2()}) {
    for (const nn::Parameter* p : net->parameters()) out.push_back(p->value());
  }
  out.push_back(Matrix::Constant(1, 1, agent.log_alpha()));
  return out;
}

TEST(SacTest, SameSeedGivesBitIdenticalUpdates) {
  const ReplayBuffer buffer = random_buffer(500, 1);
  Sac a(tiny_config(), 7), b(tiny_config(), 7), c(tiny_config(), 8);
  for (int step = 1; step <= 20; ++step) {
    a.update(buffer, step);
    b.update(buffer, step);
    c.update(buffer, step);
  }
  const auto va = all_values(a), vb = all_values(b), vc = all_values(c);
  bool any_difference_to_other_seed = false;
  for (size_t i = 0; i < va.size(); ++i) {
    EXPECT_EQ(va[i], vb[i]) << "parameter " << i;
    any_difference_to_other_seed |= va[i] != vc[i];
  }
  EXPECT_TRUE(any_difference_to_other_seed);
}

TEST(SacTest, InitialStateAndSchedule) {
  const SacConfig config = tiny_config();
  Sac agent(config, 3);
  EXPECT_NEAR(agent.alpha(), 0.1f, 1e-7);
  EXPECT_EQ(config.target_entropy(), -2.0f);
  // target = copy of the critic at start
  EXPECT_EQ(agent.target_critic1().parameters()[0]->value(), agent.critic1().parameters()[0]->value());
  const ReplayBuffer buffer = random_buffer(300, 2);
  const Matrix target_before = agent.target_critic1().parameters()[0]->value();
  SacUpdateStats odd = agent.update(buffer, 1);
  EXPECT_FALSE(odd.target_updated);
  EXPECT_TRUE(odd.actor_updated);
  EXPECT_EQ(agent.target_critic1().parameters()[0]->value(), target_before);  // odd step: no Polyak
  const Matrix critic_before_even = agent.critic1().parameters()[0]->value();
  SacUpdateStats even = agent.update(buffer, 2);
  EXPECT_TRUE(even.target_updated);
  const Matrix critic_after = agent.critic1().parameters()[0]->value();
  const Matrix expected = 0.005f * critic_after + 0.995f * target_before;
  EXPECT_TRUE(agent.target_critic1().parameters()[0]->value().isApprox(expected, 1e-6f));
  EXPECT_NE(critic_before_even, critic_after);
  EXPECT_NE(agent.alpha(), 0.1f);  // temperature is learnt
  EXPECT_EQ(agent.updates(), 2);
}

TEST(SacTest, ResetCriticKeepsActorAndTemperature) {
  Sac agent(tiny_config(), 4);
  const ReplayBuffer buffer = random_buffer(300, 3);
  for (int step = 1; step <= 5; ++step) agent.update(buffer, step);
  const Matrix actor = agent.actor().parameters()[0]->value();
  const Matrix critic = agent.critic1().parameters()[0]->value();
  const float log_alpha = agent.log_alpha();
  agent.reset_critic();
  EXPECT_EQ(agent.actor().parameters()[0]->value(), actor);
  EXPECT_EQ(agent.log_alpha(), log_alpha);
  EXPECT_NE(agent.critic1().parameters()[0]->value(), critic);
  EXPECT_EQ(agent.target_critic2().parameters()[2]->value(), agent.critic2().parameters()[2]->value());
  agent.update(buffer, 6);  // the new optimiser works with the new nets
}

TEST(SacTest, IntrinsicRewardReplacesStoredReward) {
  const ReplayBuffer buffer = random_buffer(300, 4);
  Sac a(tiny_config(), 5), b(tiny_config(), 5);
  int64_t seen_rows = 0;
  IntrinsicReward big = [&](const Matrix& obs, Matrix& reward) {
    seen_rows = obs.rows();
    reward = Matrix::Constant(obs.rows(), 1, 100.0f);
  };
  const SacUpdateStats plain = a.update(buffer, 1);
  const SacUpdateStats intrinsic = b.update(buffer, 1, &big);
  EXPECT_EQ(seen_rows, 64);
  EXPECT_GT(intrinsic.mean_q, plain.mean_q + 50.0);  // y = r + gamma ... with r = 100
  IntrinsicReward wrong = [](const Matrix& obs, Matrix& reward) { reward = Matrix::Zero(obs.rows() + 1, 1); };
  EXPECT_THROW(b.update(buffer, 2, &wrong), std::invalid_argument);
}

TEST(SacTest, ActionsInRangeAndDeterministicIsTanhMean) {
  Sac agent(tiny_config(), 6);
  Matrix obs = Matrix::Random(10, 5) * 3.0f;
  const Matrix sampled = agent.act_batch(obs, true);
  EXPECT_LE(sampled.cwiseAbs().maxCoeff(), 1.0f);
  const Matrix mean = agent.act_batch(obs, false);
  const Matrix expected = agent.actor().predict(obs).leftCols(2).array().tanh().matrix();
  EXPECT_EQ(mean, expected);
  EXPECT_EQ(agent.act_batch(obs, false), mean);
  EXPECT_NE(agent.act_batch(obs, true), sampled);
  EXPECT_THROW(agent.act_batch(Matrix::Zero(1, 4), false), std::invalid_argument);
}

TEST(SacTest, CheckpointResumesIdentically) {
  const std::string path = ::testing::TempDir() + "sac_test.ckpt";
  const ReplayBuffer buffer = random_buffer(300, 5);
  Sac a(tiny_config(), 9);
  for (int step = 1; step <= 3; ++step) a.update(buffer, step);
  a.save(path);
  Sac b(tiny_config(), 1234);
  b.load(path);
  EXPECT_EQ(b.updates(), 3);
  for (int step = 4; step <= 6; ++step) {
    a.update(buffer, step);
    b.update(buffer, step);
  }
  const auto va = all_values(a), vb = all_values(b);
  for (size_t i = 0; i < va.size(); ++i) EXPECT_EQ(va[i], vb[i]) << "parameter " << i;

  SacConfig other = tiny_config();
  other.hidden = {32, 16};
  Sac c(other, 1);
  EXPECT_THROW(c.load(path), std::runtime_error);
  EXPECT_THROW(c.load(path + ".missing"), std::runtime_error);
  std::remove(path.c_str());
}

TEST(SacTest, Bf16UpdateRuns) {
  if (!nn::cpu_supports_bf16()) GTEST_SKIP() << "no bf16 on this CPU";
  const ReplayBuffer buffer = random_buffer(300, 6);
  Sac agent(tiny_config(nn::Precision::kBf16), 10);
  EXPECT_EQ(agent.actor().precision(), nn::Precision::kBf16);
  for (int step = 1; step <= 5; ++step) {
    const SacUpdateStats s = agent.update(buffer, step);
    EXPECT_TRUE(std::isfinite(s.critic_loss));
    EXPECT_TRUE(std::isfinite(s.actor_loss));
  }
}

TEST(SacTest, CriticsSideBySideGiveIdenticalResults) {
  // 512-wide critics at batch 512: each hidden product is 268 MFLOP, above the parallel threshold.
  SacConfig config = SacConfig::small(5, 2);
  config.hidden = {512, 512};
  config.batch_size = 512;
  config.precision = nn::Precision::kFp32;
  SacConfig sequential = config;
  sequential.parallel_critics = false;
  const ReplayBuffer buffer = random_buffer(1000, 8);
  Sac a(config, 11), b(sequential, 11);
  for (int step = 1; step <= 3; ++step) {
    a.update(buffer, step);
    b.update(buffer, step);
  }
  const auto va = all_values(a), vb = all_values(b);
  for (size_t i = 0; i < va.size(); ++i) EXPECT_EQ(va[i], vb[i]) << "parameter " << i;
}

// The two-thread schedule for single-threaded shapes against the sequential update: same parameters, same
// statistics, bit for bit, on actor steps and non-actor steps, with the stored and an intrinsic reward.
void expect_overlap_matches_sequential(nn::Precision precision) {
  SacConfig config = tiny_config(precision);
  config.actor_update_frequency = 2;  // steps 1, 3 skip the actor: both branches of the schedule run
  SacConfig sequential = config;
  sequential.parallel_critics = false;
  ASSERT_TRUE(detail::overlapped_update_applies(config));
  ASSERT_FALSE(detail::overlapped_update_applies(sequential));
  const ReplayBuffer buffer = random_buffer(1000, 9);
  Sac a(config, 13), b(sequential, 13);
  const IntrinsicReward intrinsic = [](const Matrix& obs, Matrix& reward) { reward = obs.col(0) * 0.5f; };
  for (int step = 1; step <= 6; ++step) {
    const IntrinsicReward* r = step >= 5 ? &intrinsic : nullptr;
    const SacUpdateStats sa = a.update(buffer, step, r), sb = b.update(buffer, step, r);
    EXPECT_EQ(sa.critic_loss, sb.critic_loss) << "step " << step;
    EXPECT_EQ(sa.actor_loss, sb.actor_loss) << "step " << step;
    EXPECT_EQ(sa.alpha_loss, sb.alpha_loss) << "step " << step;
    EXPECT_EQ(sa.alpha, sb.alpha) << "step " << step;
    EXPECT_EQ(sa.entropy, sb.entropy) << "step " << step;
    EXPECT_EQ(sa.mean_q, sb.mean_q) << "step " << step;
    EXPECT_EQ(sa.actor_updated, sb.actor_updated);
    EXPECT_EQ(sa.target_updated, sb.target_updated);
  }
  const auto va = all_values(a), vb = all_values(b);
  ASSERT_EQ(va.size(), vb.size());
  for (size_t i = 0; i < va.size(); ++i) EXPECT_EQ(va[i], vb[i]) << "parameter " << i;
  EXPECT_NE(all_values(a)[0], Sac(config, 13).actor().parameters()[0]->value());  // the updates did move it
}

TEST(SacTest, OverlappedUpdateIsBitIdenticalToSequential) {
  if (nn::max_threads() < 2) GTEST_SKIP() << "one thread: the overlapped schedule is never used";
  expect_overlap_matches_sequential(nn::Precision::kFp32);
  if (nn::cpu_supports_bf16()) expect_overlap_matches_sequential(nn::Precision::kBf16);
}

TEST(SacTest, OverlappedUpdateOnlyForSingleThreadedShapes) {
  if (nn::max_threads() < 2) GTEST_SKIP() << "one thread";
  EXPECT_TRUE(detail::overlapped_update_applies(SacConfig::small(24, 6)));
  EXPECT_TRUE(detail::overlapped_update_applies(SacConfig::metaworld(39, 4)));
  // 1024-wide layers at batch 1024 (2.1 GFLOP products) run on all threads: the side-by-side critics instead.
  EXPECT_FALSE(detail::overlapped_update_applies(SacConfig::dmcontrol(24, 6)));
}

TEST(ParallelPairTest, RunsBothAndPropagatesErrors) {
  ParallelPair pair;
  int first = 0, second = 0;
  for (int i = 0; i < 100; ++i) pair.run([&] { ++first; }, [&] { ++second; });
  EXPECT_EQ(first, 100);
  EXPECT_EQ(second, 100);
  EXPECT_THROW(pair.run([] {}, [] { throw std::runtime_error("second"); }), std::runtime_error);
  EXPECT_THROW(pair.run([] { throw std::invalid_argument("first"); }, [] {}), std::invalid_argument);
  pair.run([&] { ++first; }, [&] { ++second; });  // still usable after an error
  EXPECT_EQ(second, 101);
}

TEST(SacTest, ConfigPresetsAndValidation) {
  const SacConfig dmc = SacConfig::preset("dmcontrol", 24, 6);
  EXPECT_EQ(dmc.hidden, (std::vector<int>{1024, 1024}));
  EXPECT_EQ(dmc.batch_size, 1024);
  EXPECT_FLOAT_EQ(dmc.actor_lr, 5e-4f);
  const SacConfig mw = SacConfig::preset("metaworld", 39, 4);
  EXPECT_EQ(mw.hidden, (std::vector<int>{256, 256, 256}));
  EXPECT_EQ(mw.batch_size, 512);
  EXPECT_FLOAT_EQ(mw.critic_lr, 3e-4f);
  EXPECT_FLOAT_EQ(mw.alpha_lr, 1e-4f);
  EXPECT_THROW(SacConfig::preset("huge", 1, 1), std::invalid_argument);
  SacConfig bad = SacConfig::small(3, 1);
  bad.tau = 2.0f;
  EXPECT_THROW(Sac(bad, 0), std::invalid_argument);
}

}  // namespace
}  // namespace surf::rl
