// Internal: one SAC update (spec §7.3) scheduled on two threads, for agents whose products all run on one
// thread (the Meta-world, small and fast presets: every product under nn::parallel_min_flops()). Each net
// still runs exactly the products of the sequential update, in the same order, on one thread, so the result
// is bit-identical to it; only independent work overlaps: the actor's passes with the critics' forward
// passes, target 1 with target 2, critic 1 with critic 2 (forward, backward, Adam), in the actor's backward
// each layer's weight-gradient with its input-gradient product, the actor's Adam step with the Polyak update.
#pragma once

#include <cstdint>

#include "surf/nn/adam.h"
#include "surf/rl/parallel_pair.h"
#include "surf/rl/replay_buffer.h"
#include "surf/rl/sac.h"
#include "surf/rl/sac_losses.h"

namespace surf::rl::detail {

struct OverlapNets {
  Mlp& actor;
  Mlp& q1;
  Mlp& q2;
  Mlp& target1;
  Mlp& target2;
  nn::Adam& actor_optimizer;
  nn::Adam& critic_optimizer;  // over q1's parameters, then q2's
  nn::Adam& alpha_optimizer;
  nn::Parameter& log_alpha;
  ParallelPair& pair;
};

// Buffers reused by every update. The caller draws the two noises from the agent's RNG in the sequential
// update's order (next-action noise, then, on actor steps, the actor noise).
struct OverlapWorkspace {
  Matrix noise_next, noise_actor;
  Matrix next_output, next_obs_action, target1_q, target2_q, y, obs_action, critic_grad1, critic_grad2;
  TanhGaussianSample<float> next;
  SacLossWorkspace actor;
};

// True when every product of the actor and the critics runs on one thread and there are two threads to use.
bool overlapped_update_applies(const SacConfig& config);

// `reward` [batch, 1]: the batch's reward or the intrinsic one.
SacUpdateStats overlapped_update(const SacConfig& config, const OverlapNets& nets, const Batch& batch,
                                 const Matrix& reward, int64_t step, OverlapWorkspace& w);

}  // namespace surf::rl::detail
