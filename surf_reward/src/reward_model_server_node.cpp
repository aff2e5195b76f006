// reward_model_server: serves a trained reward model (a run folder) through ~load and ~predict.
#include <ros/ros.h>

#include <exception>

#include "reward_model_server.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "reward_model_server");
  ros::NodeHandle private_nh("~");
  try {
    surf_reward::RewardModelServer server(private_nh);
    ros::spin();
  } catch (const std::exception& e) {
    ROS_FATAL("reward_model_server: %s", e.what());
    return 1;
  }
  return 0;
}
