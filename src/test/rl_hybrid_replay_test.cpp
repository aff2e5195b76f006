// QPA's hybrid experience replay on the buffer and the agent: the split floor(B(1-w)) + floor(B w), the index
// windows [0, idx) and [idx - recent, idx), the wrap-around, and the agent's use of one batch for all losses.
// GCC 12 reports a false -Wmaybe-uninitialized inside Eigen's AVX-512 kernels used below.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <gtest/gtest.h>

#include <set>

#include "surf/rl/replay_buffer.h"
#include "surf/rl/sac.h"

namespace surf::rl {
namespace {

// Transition i has obs(0) = i, so a batch row names its index.
ReplayBuffer indexed_buffer(int n, int64_t capacity) {
  ReplayBuffer buffer(2, 1, capacity);
  for (int i = 0; i < n; ++i) {
    Eigen::VectorXf obs = Eigen::VectorXf::Constant(2, float(i)), action = Eigen::VectorXf::Zero(1);
    buffer.add(obs, action, float(i), obs, false, false);
  }
  return buffer;
}

TEST(HybridReplay, SplitAndIndexWindows) {
  const ReplayBuffer buffer = indexed_buffer(5000, 10000);
  Rng rng(4);
  Batch batch;
  const int64_t recent_steps = 1000;
  std::set<int> uniform_seen;
  int uniform_old = 0;
  for (int round = 0; round < 20; ++round) {
    buffer.sample_hybrid(512, 512, recent_steps, rng, batch);
    ASSERT_EQ(batch.size(), 1024);
    for (int i = 0; i < 512; ++i) {
      const int index = int(batch.obs(i, 0));
      ASSERT_GE(index, 0);
      ASSERT_LT(index, 5000);
      uniform_seen.insert(index);
      uniform_old += index < 4000;
    }
    for (int i = 512; i < 1024; ++i) {  // the recent part: [idx - 1000, idx) = [4000, 5000)
      const int index = int(batch.obs(i, 0));
      ASSERT_GE(index, 4000);
      ASSERT_LT(index, 5000);
    }
  }
  EXPECT_GT(uniform_seen.size(), 3000u);                  // the uniform part covers the whole buffer
  EXPECT_NEAR(uniform_old / (20.0 * 512), 0.8, 0.03);   // 4000 of 5000 indices lie before the window
  EXPECT_THROW(buffer.sample_hybrid(1, 1, 5001, rng, batch), std::invalid_argument);
  EXPECT_THROW(buffer.sample_hybrid(1, 1, 0, rng, batch), std::invalid_argument);
}

TEST(HybridReplay, WindowFollowsTheNewestTransitionsAfterAWrap) {
  const ReplayBuffer buffer = indexed_buffer(130, 100);  // rows 0..29 hold 100..129, rows 30..99 hold 30..99
  Rng rng(2);
  Batch batch;
  std::set<int> seen;
  for (int k = 0; k < 50; ++k) {
    buffer.sample_hybrid(0, 64, 40, rng, batch);
    for (int i = 0; i < batch.size(); ++i) seen.insert(int(batch.obs(i, 0)));
  }
  EXPECT_EQ(*seen.begin(), 90);    // the 40 newest: 90 .. 129
  EXPECT_EQ(*seen.rbegin(), 129);
  EXPECT_EQ(seen.size(), 40u);
}

SacConfig tiny() {
  SacConfig c = SacConfig::small(2, 1);
  c.hidden = {16, 16};
  c.batch_size = 65;  // odd: floor(65 * 0.5) + floor(65 * 0.5) = 64 rows
  c.precision = nn::Precision::kFp32;
  return c;
}

TEST(HybridReplay, AgentDrawsTheSplitFromTheWindow) {
  const ReplayBuffer buffer = indexed_buffer(300, 300);
  SacUpdateOptions hybrid;
  hybrid.recent_steps = 50;
  hybrid.omega = 0.5;
  Sac agent(tiny(), 3);
  const SacUpdateStats stats = agent.update(buffer, 0, hybrid);
  // One batch for the critic, the actor and alpha (all updated at step 0): 32 uniform + 32 of [250, 300).
  EXPECT_TRUE(stats.actor_updated);
  const Batch& batch = agent.last_batch();
  ASSERT_EQ(batch.size(), 64);
  int old = 0;
  for (int i = 0; i < 32; ++i) old += batch.obs(i, 0) < 250;
  EXPECT_GT(old, 16);
  for (int i = 32; i < 64; ++i) {
    EXPECT_GE(batch.obs(i, 0), 250);
    EXPECT_LT(batch.obs(i, 0), 300);
  }
  // Without the option: B uniform rows.
  agent.update(buffer, 1);
  EXPECT_EQ(agent.last_batch().size(), 65);
  hybrid.omega = 1.0;
  EXPECT_THROW(agent.update(buffer, 2, hybrid), std::invalid_argument);
}

}  // namespace
}  // namespace surf::rl
