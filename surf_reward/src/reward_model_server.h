// Serves a trained reward model (a run's checkpoint) over ROS: ~load a run folder, ~predict r_hat for a batch of
// steps. A translation layer over surf_core's RewardEnsemble; no learning here.
#pragma once

#include <ros/ros.h>
#include <surf_msgs/LoadRewardModel.h>
#include <surf_msgs/PredictReward.h>

#include <memory>
#include <mutex>
#include <string>

#include "surf/reward/reward_ensemble.h"

namespace surf_reward {

class RewardModelServer {
 public:
  RewardModelServer(ros::NodeHandle& private_nh);

  bool load(surf_msgs::LoadRewardModel::Request& req, surf_msgs::LoadRewardModel::Response& res);
  bool predict(surf_msgs::PredictReward::Request& req, surf_msgs::PredictReward::Response& res);

 private:
  // Builds the ensemble a run folder describes and loads its weights; throws with the reason.
  void load_folder(const std::string& folder, std::string& task);

  std::mutex mutex_;
  std::unique_ptr<surf::reward::RewardEnsemble> ensemble_;
  std::string task_;
  uint32_t version_ = 0;
  ros::ServiceServer load_srv_, predict_srv_;
};

}  // namespace surf_reward
