// reward_node's parameters: every one comes from config/reward_node.yaml (surf_msgs::required_param says so).
#pragma once

#include <surf_msgs/node_support.h>

#include <string>

namespace surf_reward {

template <typename T>
T reward_node_param(const ros::NodeHandle& nh, const std::string& name) {
  return surf_msgs::required_param<T>(nh, name, "config/reward_node.yaml");
}

}  // namespace surf_reward
