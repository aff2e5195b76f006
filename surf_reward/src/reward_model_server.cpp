#include "reward_model_server.h"

#include <cmath>
#include <stdexcept>

#include "surf/loop/reward_model_folder.h"

namespace surf_reward {

RewardModelServer::RewardModelServer(ros::NodeHandle& p) {
  std::string folder;
  if (!p.getParam("run_folder", folder))
    throw std::invalid_argument("parameter ~run_folder is required (load config/reward_model_server.yaml)");
  if (!folder.empty()) {
    std::string task;
    load_folder(folder, task);
    ROS_INFO("reward_model_server: loaded %s (task %s)", folder.c_str(), task.c_str());
  } else {
    ROS_INFO("reward_model_server: no model yet; call ~load with a run folder");
  }
  load_srv_ = p.advertiseService("load", &RewardModelServer::load, this);
  predict_srv_ = p.advertiseService("predict", &RewardModelServer::predict, this);
}

void RewardModelServer::load_folder(const std::string& folder, std::string& task) {
  surf::LoadedRewardModel model = surf::load_reward_model_folder(folder);
  std::lock_guard<std::mutex> lock(mutex_);
  ensemble_ = std::move(model.ensemble);
  task_ = task = model.task;
  ++version_;
}

bool RewardModelServer::load(surf_msgs::LoadRewardModel::Request& req, surf_msgs::LoadRewardModel::Response& res) {
  try {
    load_folder(req.run_folder, res.task);
    std::lock_guard<std::mutex> lock(mutex_);
    res.obs_dim = ensemble_->config().obs_dim;
    res.action_dim = ensemble_->config().action_dim;
    res.model_version = version_;
    res.ok = true;
    ROS_INFO("reward_model_server: loaded %s (task %s, version %u)", req.run_folder.c_str(), res.task.c_str(),
             version_);
  } catch (const std::exception& e) {
    res.ok = false;
    res.error = e.what();
    ROS_WARN("reward_model_server: load refused: %s", e.what());
  }
  return true;
}

bool RewardModelServer::predict(surf_msgs::PredictReward::Request& req, surf_msgs::PredictReward::Response& res) {
  std::lock_guard<std::mutex> lock(mutex_);
  res.model_version = version_;
  try {
    if (!ensemble_) throw std::invalid_argument("no reward model loaded (call ~load)");
    const size_t ds = ensemble_->config().obs_dim, da = ensemble_->config().action_dim, n = req.rows;
    if (req.obs.size() != n * ds || req.action.size() != n * da)
      throw std::invalid_argument("rows " + std::to_string(n) + " need " + std::to_string(n * ds) + " obs and " +
                                  std::to_string(n * da) + " action values, got " + std::to_string(req.obs.size()) +
                                  " and " + std::to_string(req.action.size()));
    res.reward.resize(n);
    ensemble_->predict(req.obs.data(), req.action.data(), static_cast<int64_t>(n), res.reward.data());
    res.ok = true;
  } catch (const std::exception& e) {
    res.ok = false;
    res.error = e.what();
    res.reward.clear();
  }
  return true;
}

}  // namespace surf_reward
