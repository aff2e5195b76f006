// Soft actor-critic exactly as spec §7 (B-Pref / PEBBLE agent): tanh-Gaussian actor, double-Q critic with a
// Polyak target, learnt temperature, separate Adams, the critic-reset PEBBLE needs, save/load.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "surf/nn/adam.h"
#include "surf/nn/mlp.h"
#include "surf/rl/replay_buffer.h"
#include "surf/rl/sac_config.h"

namespace surf::rl {

// PEBBLE pre-training: given the batch's current observations [batch, obs_dim], writes the reward [batch, 1]
// used instead of the stored one.
using nn::Mlp;

using IntrinsicReward = std::function<void(const Matrix& obs, Matrix& reward)>;

struct SacUpdateStats {
  double critic_loss = 0;
  double actor_loss = 0;  // 0 when the actor was not updated at this step
  double alpha_loss = 0;
  double alpha = 0;    // after the update
  double entropy = 0;  // -mean log pi of the actor batch
  double mean_q = 0;   // mean target y of the critic batch
  bool actor_updated = false;
  bool target_updated = false;
  // Wall time of the phases in milliseconds (for benchmarks): critic target, critic step, actor + alpha step,
  // Polyak update.
  double ms_target = 0, ms_critic = 0, ms_actor = 0, ms_polyak = 0;
};

// What one update samples and which reward its critic target uses (defaults: the plain SAC step).
struct SacUpdateOptions {
  const IntrinsicReward* intrinsic = nullptr;  // replaces the stored reward (PEBBLE pre-training)
  // QPA's hybrid replay when recent_steps > 0: floor(B (1 - omega)) rows uniform over the buffer, then
  // floor(B omega) uniform over its last recent_steps transitions; the one batch feeds critic, actor and alpha.
  int64_t recent_steps = 0;
  double omega = 0.5;
  // RUNE: the critic target's reward is r_hat + bonus_weight * the batch's bonus column (beta_t * r_int); the
  // actor's and alpha's losses do not see it. 0: the stored reward alone.
  float bonus_weight = 0.0f;
};

class Sac {
 public:
  Sac(const SacConfig& config, uint64_t seed);
  ~Sac();
  Sac(Sac&&) noexcept;
  Sac& operator=(Sac&&) noexcept;

  // One action per row of obs [n, obs_dim]: a sample of pi (sample = true) or tanh(mean); clamped to [-1, 1].
  Matrix act_batch(const Matrix& obs, bool sample);
  Eigen::VectorXf act(const Eigen::VectorXf& obs, bool sample);

  // One gradient step (§7.3) on a batch sampled from `buffer`; `step` decides the actor and target updates
  // (step % frequency == 0, as the reference). `intrinsic` (may be null) replaces the stored reward.
  SacUpdateStats update(const ReplayBuffer& buffer, int64_t step, const IntrinsicReward* intrinsic = nullptr);
  SacUpdateStats update(const ReplayBuffer& buffer, int64_t step, const SacUpdateOptions& options);
  // The same step on a given batch (tests, benchmarks); options.recent_steps is ignored (no sampling).
  SacUpdateStats update_on_batch(const Batch& batch, int64_t step,
                                 const IntrinsicReward* intrinsic = nullptr);
  SacUpdateStats update_on_batch(const Batch& batch, int64_t step, const SacUpdateOptions& options);

  // The batch update(buffer, ...) sampled last (tests, diagnostics).
  const Batch& last_batch() const;

  // PEBBLE after pre-training: fresh Q1, Q2 (new random init), target = copy, new critic Adam. The actor, its
  // Adam and log alpha are kept.
  void reset_critic();

  const SacConfig& config() const;
  float alpha() const;
  float log_alpha() const;
  int64_t updates() const;  // update() calls so far
  Mlp& actor();
  Mlp& critic1();
  Mlp& critic2();
  Mlp& target_critic1();
  Mlp& target_critic2();

  // Versioned "sac" checkpoint: nets, target nets, the three Adams, log alpha, the update counter and the RNG
  // state (so a resumed run continues identically). load() requires the same obs/action dims and hidden
  // sizes; on error this agent is unchanged.
  void save(const std::string& path) const;
  void load(const std::string& path);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace surf::rl
