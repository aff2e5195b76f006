// reward_node's RewardLearnerProgress messages (issue 22): what a feedback round is doing, at most one message
// per period (stage changes always go out), for the agent's progress line and the human teacher GUI.
#pragma once

#include <ros/ros.h>

#include <string>

#include "surf/loop/reward_learning.h"

namespace surf_reward {

class LearnerProgressPublisher {
 public:
  LearnerProgressPublisher() = default;
  LearnerProgressPublisher(ros::NodeHandle& nh, const std::string& topic, double period, int rounds_planned);
  // Publishes `p` unless one of the same round and stage went out less than `period` ago (and `force` is false).
  void publish(const surf::LearnerProgress& p, bool force);

 private:
  ros::Publisher pub_;
  double period_ = 2.0;
  int rounds_planned_ = 0;
  ros::WallTime last_;
  int last_round_ = -1;
  surf::LearnerStage last_stage_ = surf::LearnerStage::kTeacher;
};

}  // namespace surf_reward
