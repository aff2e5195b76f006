#include "surf/loop/reward_model_folder.h"

#include <filesystem>
#include <stdexcept>

#include "surf/common/rng.h"
#include "surf/loop/experiment_config.h"
#include "surf/tasks/task.h"

namespace surf {

LoadedRewardModel load_reward_model_folder(const std::string& folder, nn::Precision precision) {
  const std::string config_file = folder + "/config.yaml", model_file = folder + "/checkpoint/reward.ckpt";
  if (!std::filesystem::exists(config_file))
    throw std::invalid_argument(folder + ": no config.yaml (not a run folder)");
  const ExperimentConfig config = load_resolved_config(config_file);
  if (config.method == "sac") throw std::invalid_argument("run " + folder + " used the true reward (method sac)");
  if (!std::filesystem::exists(model_file)) throw std::invalid_argument(folder + ": no checkpoint/reward.ckpt");
  const auto spec = make_task(config.task)->spec();
  reward::RewardEnsembleConfig e;
  e.obs_dim = spec.obs_dim;
  e.action_dim = spec.action_dim;
  e.members = config.reward.ensemble;
  e.hidden = config.reward.hidden;
  e.lr = static_cast<float>(config.reward.lr);
  e.precision = precision == nn::Precision::kAuto ? nn::parse_precision(config.precision) : precision;
  Rng rng(0);  // the weights come from the file
  LoadedRewardModel out;
  out.ensemble = std::make_unique<reward::RewardEnsemble>(e, rng);
  out.ensemble->load(model_file);
  out.task = config.task;
  out.method = config.method;
  return out;
}

}  // namespace surf
