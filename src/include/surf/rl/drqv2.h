// The DrQ-v2 agent (spec/pixels.md §2): the pixel encoder, a DDPG-style actor whose std follows a linear
// schedule, a double-Q critic with its own trunk, a target critic (full copy, trunk included; no target
// encoder), three Adams. One update: random shifts of obs and next_obs (independent), critic loss -> critic +
// encoder, actor loss on the detached features (no entropy term), Polyak update of the whole target critic.
// Updates happen every `update_every` agent steps (DrQ-v2: 2); ROS-free, seeded and deterministic.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <string>

#include "surf/nn/drq_encoder.h"
#include "surf/nn/precision.h"
#include "surf/rl/drqv2_losses.h"
#include "surf/rl/frame_replay.h"

namespace surf::rl {

struct DrqV2Config {
  nn::DrqEncoderSpec encoder;  // 9x84x84 -> 39,200 features by default; smaller images for tests
  int action_dim = 0;          // required
  int feature_dim = 50;
  int hidden = 1024;
  nn::Activation hidden_activation = nn::Activation::kRelu;
  float lr = 1e-4f;  // all three Adams (betas 0.9, 0.999, eps 1e-8)
  float tau = 0.01f;  // Polyak rate of the target critic
  // std = linear(std_init, std_final, std_duration) over AGENT steps: walker 100k, cheetah / quadruped 500k.
  double std_init = 1.0, std_final = 0.1;
  int64_t std_duration = 100000;
  float stddev_clip = 0.3f;  // noise clip of the target and actor samples (acting uses none)
  int64_t num_expl_steps = 2000;  // uniform random actions before this agent step (not in eval)
  // (DrQ-v2 also makes no update before agent step 2000 = num_seed_frames / 2: the loop decides that.)
  int update_every = 2;           // update() acts when step % update_every == 0
  int shift_pad = 4;              // random shift: replicate-pad, integer crop
  // Sampling settings the agent does not apply itself (the FrameReplay does: its batch carries γ^n as the
  // discount); kept here so one config describes a run. Walker: batch 512, n-step 1; others 256, 3.
  int batch = 256;
  int n_step = 3;
  double gamma = 0.99;
  nn::Precision precision = nn::Precision::kFp32;

  void validate() const;  // throws std::invalid_argument naming the bad field
  DrqNetShape net_shape() const;
  // FrameReplayConfig with this config's n_step, gamma and a frame geometry matching the encoder (the
  // encoder's channels must be a multiple of frame_stack).
  FrameReplayConfig replay_config(int frame_stack = 3, int64_t capacity = 1'000'000) const;
};

// σ at agent step `step`: std_init + (std_final - std_init) * clip(step / std_duration, 0, 1).
double drqv2_stddev(const DrqV2Config& config, int64_t step);

struct DrqV2UpdateStats {
  bool updated = false;  // false when step % update_every != 0 (nothing else is set then)
  double critic_loss = 0, actor_loss = 0;
  double mean_q1 = 0, mean_q2 = 0, mean_target = 0;
  double stddev = 0;
  double ms_encode = 0, ms_critic = 0, ms_actor = 0, ms_polyak = 0;  // wall time of the phases
};

class DrqV2Agent {
 public:
  DrqV2Agent(const DrqV2Config& config, uint64_t seed);
  ~DrqV2Agent();
  DrqV2Agent(DrqV2Agent&&) noexcept;
  DrqV2Agent& operator=(DrqV2Agent&&) noexcept;

  // One action for one stack (encoder().input_size() bytes). eval: the deterministic mu. Otherwise uniform in
  // [-1, 1] before num_expl_steps, then clamp(mu + σ(step) ε, ±(1 - 1e-6)) without a noise clip.
  Eigen::VectorXf act(const std::uint8_t* stack, int64_t step, bool eval);

  // One update on the batch when step % update_every == 0 (else returns stats.updated = false and leaves
  // everything alone). The batch's obs / next_obs must match the encoder's input shape.
  DrqV2UpdateStats update(const FrameBatch& batch, int64_t step);

  // SURF-pixel's critic reset after its first feedback session (spec/pixels.md §4): new Q networks (trunk
  // included, drawn from the agent's RNG), the target a copy of them, a new critic Adam; the encoder, the actor
  // and their Adams are kept.
  void reset_critic();

  const DrqV2Config& config() const;
  int64_t updates() const;
  nn::DrqEncoder& encoder();
  DrqActor& actor();
  DrqCritic& critic();
  DrqCritic& target_critic();
  // FLOP of one update at this batch size: 2 encoder forwards + 1 backward (conv1 weight-gradient only),
  // the actor and target forwards, the critic's forward + backward, the actor loss (2 forwards + backward).
  double update_flop(int64_t batch) const;

  // Versioned "drqv2" checkpoint: encoder, actor, critic, target critic, the three Adams, the update count
  // and the RNG state (a resumed agent continues identically). load() requires the same shapes; on error this
  // agent is unchanged.
  void save(const std::string& path) const;
  void load(const std::string& path);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace surf::rl
