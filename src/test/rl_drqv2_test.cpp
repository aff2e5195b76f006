// The DrQ-v2 agent: the std schedule and acting, determinism by seed (byte-identical checkpoints), resuming,
// the target critic's Polyak update, the encoder learning from the critic loss only, bf16 against fp32, bad inputs, and a
// learning test on a synthetic pixel task built here (fp32 and bf16) (a bright dot the 2-D action moves towards a fixed
// target, seen only through 32x32 frames).
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "surf/rl/drqv2.h"

namespace surf::rl {
namespace {

constexpr int kSize = 32;  // frame side of the synthetic task

DrqV2Config small_config() {
  DrqV2Config c;
  c.encoder.channels = 3;  // three stacked 1-channel frames
  c.encoder.height = kSize;
  c.encoder.width = kSize;
  c.encoder.filters = 8;  // 32 -> 15 -> 13 -> 11 -> 9: 648 features
  c.action_dim = 2;
  c.feature_dim = 16;
  c.hidden = 64;
  c.shift_pad = 2;
  c.batch = 32;
  c.n_step = 3;
  c.gamma = 0.9;
  c.num_expl_steps = 0;
  return c;
}

std::string temp_path(const std::string& name) {
  return testing::TempDir() + "drqv2_" + name + "_" + std::to_string(::getpid());
}

std::string file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

std::vector<float> flat(const std::vector<nn::Parameter*>& params) {
  std::vector<float> out;
  for (const nn::Parameter* p : params) out.insert(out.end(), p->value().data(), p->value().data() + p->size());
  return out;
}

// A replay of random frames: 3 episodes of 12 steps.
FrameReplay random_replay(const DrqV2Config& c, uint64_t seed, bool zero_discount = false) {
  FrameReplay replay(c.replay_config(3, 10000));
  Rng rng(seed);
  std::vector<uint8_t> frame(replay.frame_bytes());
  auto draw = [&] {
    for (uint8_t& v : frame) v = static_cast<uint8_t>(rng.integer(0, 255));
  };
  for (int e = 0; e < 3; ++e) {
    draw();
    replay.start_episode(frame.data());
    for (int t = 0; t < 12; ++t) {
      draw();
      const Eigen::Vector2f a(static_cast<float>(rng.uniform(-1, 1)), static_cast<float>(rng.uniform(-1, 1)));
      replay.add(frame.data(), a, static_cast<float>(rng.normal()), 0.0f, zero_discount ? 0.0f : 1.0f);
    }
    replay.end_episode();
  }
  return replay;
}

TEST(DrqV2Test, StdScheduleIsLinearInAgentSteps) {
  DrqV2Config c = small_config();
  c.std_duration = 1000;
  EXPECT_DOUBLE_EQ(drqv2_stddev(c, 0), 1.0);
  EXPECT_DOUBLE_EQ(drqv2_stddev(c, 500), 0.55);
  EXPECT_DOUBLE_EQ(drqv2_stddev(c, 1000), 0.1);
  EXPECT_DOUBLE_EQ(drqv2_stddev(c, 5000), 0.1);
  EXPECT_DOUBLE_EQ(drqv2_stddev(c, -5), 1.0);
}

TEST(DrqV2Test, ActingEvalIsMuExplorationIsUniformNoiseShrinksWithTheSchedule) {
  DrqV2Config c = small_config();
  c.num_expl_steps = 100;
  c.std_duration = 1000;
  DrqV2Agent agent(c, 7);
  std::vector<uint8_t> stack(static_cast<size_t>(c.encoder.input_size()));
  Rng rng(1);
  for (uint8_t& v : stack) v = static_cast<uint8_t>(rng.integer(0, 255));
  const Eigen::VectorXf mu = agent.act(stack.data(), 0, true);
  EXPECT_EQ(agent.act(stack.data(), 5000, true), mu);  // eval ignores the step and draws nothing
  Matrix features = agent.encoder().forward(stack.data(), 1), expected;
  agent.actor().predict(features, expected);
  EXPECT_LT((expected.row(0).transpose() - mu).cwiseAbs().maxCoeff(), 1e-6f);
  // Spread of sampled actions around mu: early (σ = 1, actions clamped) vs late (σ = 0.1).
  auto spread = [&](int64_t step) {
    double s = 0;
    for (int i = 0; i < 200; ++i) {
      const Eigen::VectorXf a = agent.act(stack.data(), step, false);
      EXPECT_LE(a.cwiseAbs().maxCoeff(), 1.0f - 1e-6f);
      s += (a - mu).squaredNorm();
    }
    return std::sqrt(s / 400);
  };
  const double late = spread(1000);
  EXPECT_NEAR(late, 0.1, 0.02);
  EXPECT_GT(spread(100), 4 * late);
  // Before num_expl_steps: uniform in [-1, 1], independent of mu.
  double mean = 0;
  for (int i = 0; i < 400; ++i) mean += agent.act(stack.data(), 50, false).sum() / 800.0;
  EXPECT_LT(std::abs(mean), 0.1);
}

TEST(DrqV2Test, SameSeedSameBatchesByteIdenticalCheckpointsAndResumeContinuesIdentically) {
  const DrqV2Config c = small_config();
  const FrameReplay replay = random_replay(c, 3);
  DrqV2Agent a(c, 11), b(c, 11), other(c, 12);
  Rng sa(5), sb(5), so(5);
  FrameBatch batch;
  for (int64_t step = 0; step < 6; ++step) {
    replay.sample(c.batch, sa, batch);
    const DrqV2UpdateStats s = a.update(batch, step);
    EXPECT_EQ(s.updated, step % 2 == 0);
    replay.sample(c.batch, sb, batch);
    b.update(batch, step);
    replay.sample(c.batch, so, batch);
    other.update(batch, step);
  }
  EXPECT_EQ(a.updates(), 3);
  const std::string pa = temp_path("a"), pb = temp_path("b"), po = temp_path("o"), pr = temp_path("r");
  a.save(pa);
  b.save(pb);
  other.save(po);
  EXPECT_EQ(file_bytes(pa), file_bytes(pb));
  EXPECT_NE(file_bytes(pa), file_bytes(po));

  // A resumed agent writes the same bytes and takes the same next update.
  DrqV2Agent resumed(c, 99);
  resumed.load(pa);
  resumed.save(pr);
  EXPECT_EQ(file_bytes(pr), file_bytes(pa));
  replay.sample(c.batch, sa, batch);
  const DrqV2UpdateStats next_a = a.update(batch, 6);
  const DrqV2UpdateStats next_r = resumed.update(batch, 6);
  EXPECT_EQ(next_a.critic_loss, next_r.critic_loss);
  EXPECT_EQ(next_a.actor_loss, next_r.actor_loss);

  DrqV2Config wider = c;
  wider.hidden = 65;
  DrqV2Agent mismatched(wider, 1);
  const std::string pm = temp_path("m"), pm2 = temp_path("m2");
  mismatched.save(pm);
  EXPECT_THROW(mismatched.load(pa), std::runtime_error);
  mismatched.save(pm2);
  EXPECT_EQ(file_bytes(pm2), file_bytes(pm));  // a refused load leaves the agent as it was
  for (const std::string& p : {pa, pb, po, pr, pm, pm2}) std::remove(p.c_str());
}

TEST(DrqV2Test, TargetCriticIsPolyakAveragedIncludingItsTrunk) {
  const DrqV2Config c = small_config();
  const FrameReplay replay = random_replay(c, 4);
  DrqV2Agent agent(c, 2);
  const std::vector<float> before = flat(agent.target_critic().parameters());
  EXPECT_EQ(before, flat(agent.critic().parameters()));  // a full copy at the start
  Rng rng(1);
  FrameBatch batch;
  replay.sample(c.batch, rng, batch);
  ASSERT_TRUE(agent.update(batch, 0).updated);
  const std::vector<float> online = flat(agent.critic().parameters());
  const std::vector<float> target = flat(agent.target_critic().parameters());
  ASSERT_EQ(target.size(), before.size());
  double max_err = 0, moved = 0;
  for (size_t i = 0; i < target.size(); ++i) {
    max_err = std::max(max_err, std::abs(double(target[i]) - (0.01 * online[i] + 0.99 * before[i])));
    moved = std::max(moved, std::abs(double(online[i]) - before[i]));
  }
  EXPECT_GT(moved, 1e-5);  // the critic stepped ...
  EXPECT_LT(max_err, 1e-7 + 1e-6 * moved);  // ... and the target followed by 1 %
  // The first entries are the trunk's Linear weight: it was averaged too.
  EXPECT_NE(target[0], before[0]);
  // Off-schedule steps change nothing.
  EXPECT_FALSE(agent.update(batch, 1).updated);
  EXPECT_EQ(flat(agent.target_critic().parameters()), target);
}

TEST(DrqV2Test, EncoderLearnsFromTheCriticLossOnly) {
  // With discount 0 the critic target is the reward alone, so the actor cannot reach the encoder through the
  // target either: agents that differ only in their actor must end with the same encoder.
  const DrqV2Config c = small_config();
  const FrameReplay replay = random_replay(c, 8, /*zero_discount=*/true);
  DrqV2Agent a(c, 4), b(c, 4);
  for (nn::Parameter* p : b.actor().parameters()) p->mutable_value() *= 1.5f;
  const std::vector<float> initial = flat(a.encoder().parameters());
  Rng ra(2), rb(2);
  FrameBatch batch;
  double actor_a = 0, actor_b = 0;
  for (int64_t step = 0; step < 4; step += 2) {
    replay.sample(c.batch, ra, batch);
    actor_a += a.update(batch, step).actor_loss;
    replay.sample(c.batch, rb, batch);
    actor_b += b.update(batch, step).actor_loss;
  }
  EXPECT_NE(actor_a, actor_b);
  EXPECT_NE(flat(a.actor().parameters()), flat(b.actor().parameters()));
  EXPECT_NE(flat(a.encoder().parameters()), initial);  // the critic loss moved it
  EXPECT_EQ(flat(a.encoder().parameters()), flat(b.encoder().parameters()));
}

TEST(DrqV2Test, CriticResetDrawsNewQNetworksAndKeepsEncoderAndActor) {
  const DrqV2Config c = small_config();
  DrqV2Agent agent(c, 31);
  FrameReplay replay = random_replay(c, 32);
  Rng rng(33);
  FrameBatch batch;
  for (int64_t step = 0; step < 6; step += 2) {
    replay.sample(c.batch, rng, batch);
    agent.update(batch, step);
  }
  const std::vector<float> encoder = flat(agent.encoder().parameters()), actor = flat(agent.actor().parameters());
  const std::vector<float> critic = flat(agent.critic().parameters());
  agent.reset_critic();
  EXPECT_EQ(flat(agent.encoder().parameters()), encoder);
  EXPECT_EQ(flat(agent.actor().parameters()), actor);
  EXPECT_NE(flat(agent.critic().parameters()), critic);
  EXPECT_EQ(flat(agent.target_critic().parameters()), flat(agent.critic().parameters()));
  // Deterministic and checkpointed: a copy resumed from a save after the reset continues identically.
  const std::string path = temp_path("reset");
  agent.save(path);
  DrqV2Agent resumed(c, 99);
  resumed.load(path);
  replay.sample(c.batch, rng, batch);
  const DrqV2UpdateStats a = agent.update(batch, 6), b = resumed.update(batch, 6);
  EXPECT_TRUE(a.updated);
  EXPECT_EQ(a.critic_loss, b.critic_loss);
  EXPECT_EQ(flat(agent.critic().parameters()), flat(resumed.critic().parameters()));
  DrqV2Agent twin(c, 31);  // the same seed and updates, then the reset: the same new critic
  Rng rng2(33);
  FrameReplay replay2 = random_replay(c, 32);
  for (int64_t step = 0; step < 6; step += 2) {
    replay2.sample(c.batch, rng2, batch);
    twin.update(batch, step);
  }
  twin.reset_critic();
  resumed.load(path);
  EXPECT_EQ(flat(twin.critic().parameters()), flat(resumed.critic().parameters()));
  std::remove(path.c_str());
}

TEST(DrqV2Test, BadInputsAreRefused) {
  DrqV2Config c = small_config();
  DrqV2Agent agent(c, 1);
  FrameBatch batch;
  batch.size = 2;
  batch.obs.resize(2 * c.encoder.input_size() - 1);
  batch.next_obs.resize(2 * c.encoder.input_size());
  batch.action = Matrix::Zero(2, 2);
  batch.reward = batch.discount = Matrix::Zero(2, 1);
  EXPECT_THROW(agent.update(batch, 0), std::invalid_argument);
  batch.obs.resize(2 * c.encoder.input_size());
  batch.action = Matrix::Zero(2, 3);
  EXPECT_THROW(agent.update(batch, 0), std::invalid_argument);
  EXPECT_NO_THROW(agent.update(batch, 1));  // off-schedule: not even looked at
  EXPECT_THROW(agent.act(nullptr, 0, true), std::invalid_argument);
  c.action_dim = 0;
  EXPECT_THROW(DrqV2Agent(c, 1), std::invalid_argument);
  c = small_config();
  c.precision = nn::Precision::kBf16;
  if (nn::cpu_supports_bf16()) {
    EXPECT_EQ(DrqV2Agent(c, 1).encoder().precision(), nn::Precision::kBf16);
  } else {
    EXPECT_THROW(DrqV2Agent(c, 1), std::invalid_argument);
  }
  EXPECT_THROW(small_config().replay_config(2), std::invalid_argument);  // 3 channels are not 2-frame stacks
}

TEST(DrqV2Test, Bf16AgentFollowsTheFp32OneToRounding) {
  if (!nn::cpu_supports_bf16()) GTEST_SKIP() << "no AVX512-BF16 on this CPU";
  // Same seed, same batches: the nets start equal (the weights are fp32 in both) and the bf16 products round
  // their inputs to 8 bits of mantissa, so losses and weights stay close but not equal.
  DrqV2Config c32 = small_config(), c16 = small_config();
  c16.precision = nn::Precision::kBf16;
  const FrameReplay replay = random_replay(c32, 8);
  DrqV2Agent a(c32, 4), b(c16, 4);
  EXPECT_EQ(flat(a.encoder().parameters()), flat(b.encoder().parameters()));
  Rng ra(2), rb(2);
  FrameBatch batch;
  for (int64_t step = 0; step < 20; step += 2) {
    replay.sample(c32.batch, ra, batch);
    const DrqV2UpdateStats sa = a.update(batch, step);
    replay.sample(c16.batch, rb, batch);
    const DrqV2UpdateStats sb = b.update(batch, step);
    SCOPED_TRACE("step " + std::to_string(step));
    EXPECT_NEAR(sb.mean_q1, sa.mean_q1, 0.02 * std::abs(sa.mean_q1) + 1e-2);
    EXPECT_NEAR(sb.critic_loss, sa.critic_loss, 0.05 * sa.critic_loss + 1e-3);
    EXPECT_NEAR(sb.actor_loss, sa.actor_loss, 0.02 * std::abs(sa.actor_loss) + 1e-2);
  }
  const std::vector<float> wa = flat(a.encoder().parameters()), wb = flat(b.encoder().parameters());
  double diff = 0, norm = 0;
  for (size_t i = 0; i < wa.size(); ++i) diff += (wa[i] - wb[i]) * (wa[i] - wb[i]), norm += wa[i] * wa[i];
  EXPECT_NE(wa, wb);                              // bf16 did run
  EXPECT_LT(std::sqrt(diff / norm), 1e-2);        // 10 Adam steps at lr 1e-4 apart by rounding only
}

// ---- learning on pixels

// A 3x3 bright dot on a dark 32x32 frame at position p in [-1, 1]^2; the action moves it by 0.2 a per step;
// reward -|p - target| with a fixed target the frames do not show.
class DotTask {
 public:
  explicit DotTask(uint64_t seed) : rng_(seed) {}
  void reset() {
    p_ = Eigen::Vector2f(static_cast<float>(rng_.uniform(-1, 1)), static_cast<float>(rng_.uniform(-1, 1)));
  }
  float step(const Eigen::VectorXf& a) {
    p_ = (p_ + 0.2f * a.cwiseMax(-1.0f).cwiseMin(1.0f)).cwiseMax(-1.0f).cwiseMin(1.0f);
    return -(p_ - Eigen::Vector2f(0.5f, -0.4f)).norm();
  }
  void render(uint8_t* frame) const {
    std::memset(frame, 10, kSize * kSize);
    const int cx = static_cast<int>(std::lround((p_.x() + 1) / 2 * (kSize - 3))) + 1;
    const int cy = static_cast<int>(std::lround((p_.y() + 1) / 2 * (kSize - 3))) + 1;
    for (int y = cy - 1; y <= cy + 1; ++y)
      for (int x = cx - 1; x <= cx + 1; ++x) frame[y * kSize + x] = 250;
  }

 private:
  Rng rng_;
  Eigen::Vector2f p_;
};

constexpr int kEpisodeSteps = 20;

// Frame stacking as the pixel task does it: oldest first, the reset frame repeated.
struct Stacker {
  std::vector<uint8_t> stack = std::vector<uint8_t>(3 * kSize * kSize);
  void reset(const uint8_t* frame) {
    for (int k = 0; k < 3; ++k) std::memcpy(stack.data() + k * kSize * kSize, frame, kSize * kSize);
  }
  void push(const uint8_t* frame) {
    std::memmove(stack.data(), stack.data() + kSize * kSize, 2 * kSize * kSize);
    std::memcpy(stack.data() + 2 * kSize * kSize, frame, kSize * kSize);
  }
};

// Mean return over 10 episodes from the same seeded starts; `policy` maps a stack to an action.
template <typename Policy>
double evaluate(Policy policy) {
  DotTask task(777);
  Stacker s;
  std::vector<uint8_t> frame(kSize * kSize);
  double total = 0;
  for (int e = 0; e < 10; ++e) {
    task.reset();
    task.render(frame.data());
    s.reset(frame.data());
    for (int t = 0; t < kEpisodeSteps; ++t) {
      total += task.step(policy(s.stack.data()));
      task.render(frame.data());
      s.push(frame.data());
    }
  }
  return total / 10;
}

void learns_to_move_a_dot(nn::Precision precision) {
  DrqV2Config c = small_config();
  c.precision = precision;
  c.lr = 1e-3f;  // the test's budget is ~1,500 updates, not DrQ-v2's 500k
  c.hidden = 128;
  c.batch = 64;
  c.num_expl_steps = 400;
  c.std_duration = 2000;
  const int64_t total_steps = 3000;
  DrqV2Agent agent(c, 1);
  Rng random_policy(3);
  const double random_return = evaluate([&](const uint8_t*) {
    Eigen::VectorXf a(2);
    a << static_cast<float>(random_policy.uniform(-1, 1)), static_cast<float>(random_policy.uniform(-1, 1));
    return a;
  });
  const double untrained = evaluate([&](const uint8_t* stack) { return agent.act(stack, 0, true); });

  FrameReplay replay(c.replay_config(3, 100000));
  DotTask task(5);
  Stacker s;
  std::vector<uint8_t> frame(kSize * kSize);
  Rng sampler(9);
  FrameBatch batch;
  int64_t step = 0;
  while (step < total_steps) {
    task.reset();
    task.render(frame.data());
    s.reset(frame.data());
    replay.start_episode(frame.data());
    for (int t = 0; t < kEpisodeSteps; ++t, ++step) {
      const Eigen::VectorXf a = agent.act(s.stack.data(), step, false);
      const float r = task.step(a);
      task.render(frame.data());
      s.push(frame.data());
      replay.add(frame.data(), a, r, r);
      if (step >= c.num_expl_steps && step % c.update_every == 0) {
        replay.sample(c.batch, sampler, batch);
        agent.update(batch, step);
      }
    }
    replay.end_episode();
  }
  const double trained = evaluate([&](const uint8_t* stack) { return agent.act(stack, step, true); });
  std::printf("eval return over 10 episodes: random %.2f, untrained %.2f, trained %.2f (%lld updates)\n",
              random_return, untrained, trained, static_cast<long long>(agent.updates()));
  // The cost (negative return) at most half the random policy's, and clearly below the untrained agent's.
  EXPECT_GT(trained, 0.5 * random_return);
  EXPECT_GT(trained, 0.5 * untrained);
}

TEST(DrqV2Test, LearnsToMoveADotSeenOnlyInPixels) { learns_to_move_a_dot(nn::Precision::kFp32); }

TEST(DrqV2Test, LearnsToMoveADotSeenOnlyInPixelsInBf16) {
  if (!nn::cpu_supports_bf16()) GTEST_SKIP() << "no AVX512-BF16 on this CPU";
  learns_to_move_a_dot(nn::Precision::kBf16);
}

}  // namespace
}  // namespace surf::rl
