// reward_node: the reward learner of a PEBBLE / SURF run in the split ROS graph (episode store, query sampling,
// SURF / PEBBLE training, reward-model snapshots). Configuration from the agent's /surf/config.
#include <ros/ros.h>

#include <exception>

#include "reward_learner_bridge.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "reward_node");
  ros::NodeHandle nh, private_nh("~");
  try {
    ros::AsyncSpinner spinner(4);  // a feedback round waits for labels while other calls go on
    spinner.start();
    surf_reward::RewardLearnerBridge bridge(nh, private_nh);
    if (bridge.active()) ros::waitForShutdown();
  } catch (const std::exception& e) {
    ROS_FATAL("reward_node: %s", e.what());
    return 1;
  }
  return 0;
}
