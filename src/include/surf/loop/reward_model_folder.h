// A trained reward model on disk: a run folder (or a replay / train_offline output) holding config.yaml and
// checkpoint/reward.ckpt. Loading it needs the run's task (dimensions) and reward settings (members, layers).
#pragma once

#include <memory>
#include <string>

#include "surf/nn/precision.h"
#include "surf/reward/reward_ensemble.h"

namespace surf {

struct LoadedRewardModel {
  std::unique_ptr<reward::RewardEnsemble> ensemble;
  std::string task;    // the run's task name
  std::string method;  // pebble | surf
};

// Throws std::invalid_argument / std::runtime_error naming the folder when config.yaml or the checkpoint is
// missing, the run used the true reward (method sac), or the checkpoint does not fit the configuration.
// `precision` kAuto: the run's own setting.
LoadedRewardModel load_reward_model_folder(const std::string& folder, nn::Precision precision = nn::Precision::kAuto);

}  // namespace surf
