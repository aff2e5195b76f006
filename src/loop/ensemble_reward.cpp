#include "surf/loop/ensemble_reward.h"

namespace surf {

float ensemble_reward(reward::RewardEnsemble& ensemble, const Eigen::VectorXf& obs, const Eigen::VectorXf& action,
                      nn::Matrix& scratch, float* bonus) {
  const Eigen::Index obs_dim = obs.size(), action_dim = action.size();
  scratch.resize(1, obs_dim + action_dim);
  scratch.leftCols(obs_dim) = obs.transpose();
  scratch.rightCols(action_dim) = action.transpose();
  if (!bonus) return ensemble.predict(scratch)(0);  // one unpadded row per member
  Eigen::VectorXf mean, spread;
  ensemble.predict_mean_std(scratch, mean, spread);
  *bonus = spread(0);
  return mean(0);
}

void relabel_with_ensemble(reward::RewardEnsemble& ensemble, rl::ReplayBuffer& buffer) {
  constexpr int64_t kChunk = 8192;
  if (buffer.has_bonus()) {  // RUNE: r_hat and the members' std together, over the whole buffer
    buffer.relabel_with_bonus(
        [&](const nn::Matrix& obs, const nn::Matrix& action, nn::Matrix& reward, nn::Matrix& bonus) {
          reward.resize(obs.rows(), 1);
          bonus.resize(obs.rows(), 1);
          ensemble.predict(obs.data(), action.data(), obs.rows(), reward.data(), bonus.data());
        },
        kChunk);
    return;
  }
  buffer.relabel(
      [&](const nn::Matrix& obs, const nn::Matrix& action, nn::Matrix& reward) {
        reward.resize(obs.rows(), 1);
        ensemble.predict(obs.data(), action.data(), obs.rows(), reward.data());
      },
      kChunk);
}

}  // namespace surf
