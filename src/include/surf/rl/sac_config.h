// SAC hyperparameters (spec §7.1) with the three presets the project uses.
#pragma once

#include <string>
#include <vector>

#include "surf/nn/precision.h"

namespace surf::rl {

struct SacConfig {
  int obs_dim = 0;
  int action_dim = 0;
  std::vector<int> hidden = {1024, 1024};  // actor and each critic (ReLU, orthogonal init)
  int batch_size = 1024;
  float actor_lr = 5e-4f;
  float critic_lr = 5e-4f;
  float alpha_lr = 1e-4f;
  float beta1 = 0.9f;  // all three optimisers
  float beta2 = 0.999f;
  float discount = 0.99f;
  float tau = 0.005f;                      // Polyak factor of the target critic
  int critic_target_update_frequency = 2;  // target update when step % this == 0
  int actor_update_frequency = 1;          // actor and alpha update when step % this == 0
  float init_temperature = 0.1f;           // alpha_0 (log alpha is the learnt parameter)
  bool learnable_temperature = true;
  float log_std_min = -5.0f;
  float log_std_max = 2.0f;
  nn::Precision precision = nn::Precision::kAuto;
  // Run Q1 and Q2 side by side, one thread each, when their products are large enough to use all threads
  // anyway (nn/threading.h); otherwise each product is split across the threads. Same results either way.
  bool parallel_critics = true;

  // target entropy = -action_dim
  float target_entropy() const { return -static_cast<float>(action_dim); }
  void validate() const;  // throws std::invalid_argument naming the bad field

  // DMControl: 2x1024, batch 1024, lr 5e-4 (Walker/Cheetah; Quadruped uses 1e-4: set actor/critic_lr).
  static SacConfig dmcontrol(int obs_dim, int action_dim);
  // Meta-world: 3x256, batch 512, lr 3e-4.
  static SacConfig metaworld(int obs_dim, int action_dim);
  // A small network for tests and benches: 2x256, batch 256, lr 5e-4. Not the yaml's fast preset (batch 512):
  // runs take their SAC settings from the yaml through surf/loop/algorithm_configs.h.
  static SacConfig small(int obs_dim, int action_dim);
  // "dmcontrol" | "metaworld" | "small"
  static SacConfig preset(const std::string& name, int obs_dim, int action_dim);
};

}  // namespace surf::rl
