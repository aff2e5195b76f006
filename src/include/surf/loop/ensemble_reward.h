// r_hat from a reward ensemble, as every reward learner serves it to the agent (in process and the agent node's
// copy of reward_node's model): one step (with RUNE's bonus, the members' population std, on request) and the
// relabelling of a whole replay buffer.
#pragma once

#include <Eigen/Core>

#include "surf/nn/tensor.h"
#include "surf/reward/reward_ensemble.h"
#include "surf/rl/replay_buffer.h"

namespace surf {

// The ensemble mean at (obs, action); with `bonus`, also the members' std there. `scratch` is reused between calls.
float ensemble_reward(reward::RewardEnsemble& ensemble, const Eigen::VectorXf& obs, const Eigen::VectorXf& action,
                      nn::Matrix& scratch, float* bonus = nullptr);

// Rewrites every reward of `buffer` with the ensemble mean, and its bonus column (RUNE) when it has one.
void relabel_with_ensemble(reward::RewardEnsemble& ensemble, rl::ReplayBuffer& buffer);

}  // namespace surf
