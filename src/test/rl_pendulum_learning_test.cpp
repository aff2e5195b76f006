// Learning test: SAC with the true reward solves gym's Pendulum (dynamics written here) in fp32 and bf16.
// GCC 12 reports a false -Wmaybe-uninitialized inside Eigen's AVX-512 kernels used below.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "surf/rl/sac.h"

namespace surf::rl {
namespace {

// gym Pendulum-v1: g = 10, m = l = 1, dt = 0.05, max speed 8, max torque 2, 200-step episodes.
class Pendulum {
 public:
  explicit Pendulum(uint64_t seed) : rng_(seed) {}
  Eigen::VectorXf reset() {
    theta_ = rng_.uniform(-M_PI, M_PI);
    theta_dot_ = rng_.uniform(-1.0, 1.0);
    steps_ = 0;
    return observe();
  }
  // action in [-1, 1] is scaled to the torque range [-2, 2]. Returns the reward; `done` at the time limit.
  double step(double action, bool& done) {
    const double u = std::clamp(2.0 * action, -2.0, 2.0);
    const double th = std::remainder(theta_, 2.0 * M_PI);  // normalised to [-pi, pi]
    const double cost = th * th + 0.1 * theta_dot_ * theta_dot_ + 0.001 * u * u;
    theta_dot_ = std::clamp(theta_dot_ + (3.0 * 10.0 / 2.0 * std::sin(theta_) + 3.0 * u) * 0.05, -8.0, 8.0);
    theta_ += theta_dot_ * 0.05;
    done = ++steps_ >= 200;
    return -cost;
  }
  Eigen::VectorXf observe() const {
    Eigen::VectorXf obs(3);
    obs << static_cast<float>(std::cos(theta_)), static_cast<float>(std::sin(theta_)),
        static_cast<float>(theta_dot_);
    return obs;
  }

 private:
  Rng rng_;
  double theta_ = 0, theta_dot_ = 0;
  int steps_ = 0;
};

double evaluate(Sac& agent, Pendulum& env, int episodes) {
  double total = 0;
  for (int e = 0; e < episodes; ++e) {
    Eigen::VectorXf obs = env.reset();
    bool done = false;
    while (!done) {
      total += env.step(agent.act(obs, false)(0), done);
      obs = env.observe();
    }
  }
  return total / episodes;
}

struct Outcome {
  bool solved = false;
  int64_t steps = 0;
  double best_recent_mean = -1e9;
  double seconds = 0;
};

// Trains up to `max_steps` env steps (1000 random seed steps, then one update per step); every 1000 steps
// evaluates 5 deterministic episodes. Solved = the mean over the last two evaluations (10 episodes) > -200.
Outcome train(nn::Precision precision, uint64_t seed, int64_t max_steps) {
  SacConfig config =
      SacConfig::small(3, 1);  // the project's small preset unchanged: 2x256, batch 256, lr 5e-4
  config.precision = precision;
  Sac agent(config, seed);
  Pendulum env(seed + 1), eval_env(seed + 2);
  ReplayBuffer buffer(3, 1, max_steps);
  Rng explore(seed + 3);
  const auto start = std::chrono::steady_clock::now();
  Outcome outcome;
  std::vector<double> evaluations;
  Eigen::VectorXf obs = env.reset();
  for (int64_t step = 0; step < max_steps; ++step) {
    Eigen::VectorXf action(1);
    if (step < 1000) {
      action(0) = static_cast<float>(explore.uniform(-1.0, 1.0));
    } else {
      action = agent.act(obs, true);
    }
    if (step >= 1000) agent.update(buffer, step);
    bool done = false;
    const double reward = env.step(action(0), done);
    const Eigen::VectorXf next = env.observe();
    buffer.add(obs, action, static_cast<float>(reward), next, done, false);  // time limit: keep bootstrapping
    obs = done ? env.reset() : next;
    if ((step + 1) % 1000 == 0 && step + 1 >= 4000) {
      evaluations.push_back(evaluate(agent, eval_env, 5));
      if (evaluations.size() >= 2) {
        const double recent = 0.5 * (evaluations.end()[-1] + evaluations.end()[-2]);
        outcome.best_recent_mean = std::max(outcome.best_recent_mean, recent);
        std::printf("  %s step %6ld  eval %8.1f  mean of last two %8.1f\n", nn::to_string(precision).c_str(),
                    static_cast<long>(step + 1), evaluations.back(), recent);
        std::fflush(stdout);
        if (recent > -200.0) {
          outcome.solved = true;
          outcome.steps = step + 1;
          break;
        }
      }
    }
  }
  outcome.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return outcome;
}

void expect_solves(nn::Precision precision) {
  // SURF_PENDULUM_SEED lets a developer check other seeds; the test itself uses seed 1.
  const char* seed_text = std::getenv("SURF_PENDULUM_SEED");
  const uint64_t seed = seed_text ? std::strtoull(seed_text, nullptr, 10) : 1;
  const Outcome outcome = train(precision, seed, 15000);
  std::printf("  %s: solved %d after %ld steps, best recent mean %.1f, %.1f s\n",
              nn::to_string(precision).c_str(), outcome.solved, static_cast<long>(outcome.steps),
              outcome.best_recent_mean, outcome.seconds);
  EXPECT_TRUE(outcome.solved) << "best mean of two evaluations " << outcome.best_recent_mean;
}

TEST(PendulumLearningTest, SolvesInFp32) { expect_solves(nn::Precision::kFp32); }

TEST(PendulumLearningTest, SolvesInBf16) {
  if (!nn::cpu_supports_bf16()) GTEST_SKIP() << "no bf16 on this CPU";
  expect_solves(nn::Precision::kBf16);
}

}  // namespace
}  // namespace surf::rl
