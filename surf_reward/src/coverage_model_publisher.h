// reward_node's CoverageModel messages (PPE, docs/ppe.md "Through the ROS graph"): the learner's Morse network
// with every reward model from version 1 on, latched, so the agent's EXT uses the network of the same round.
#pragma once

#include <ros/ros.h>
#include <surf_msgs/RewardModel.h>

#include <string>

#include "surf/reward/morse_network.h"

namespace surf_reward {

class CoverageModelPublisher {
 public:
  CoverageModelPublisher() = default;  // publishes nothing (no ppe.morse)
  CoverageModelPublisher(ros::NodeHandle& nh, const std::string& topic);
  // `net` as the companion of `model` (published just before); nothing for version 0, whose round never ran.
  // An untrained network (a round without labels) still goes out: the agent waits for one per version.
  void publish(const surf::reward::MorseNetwork& net, const surf_msgs::RewardModel& model);

 private:
  ros::Publisher pub_;
};

}  // namespace surf_reward
