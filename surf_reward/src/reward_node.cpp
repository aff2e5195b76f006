// reward_node: the reward learner of a PEBBLE / SURF run in the split ROS graph (episode store, query sampling,
// SURF / PEBBLE training, reward-model snapshots). Configuration from the agent's /surf/config; with
// ~replay_transitions_topic set, the transitions of a bag played with `rosbag play --clock` instead.
#include <ros/ros.h>
#include <surf_msgs/node_support.h>

#include <exception>
#include <memory>

#include "reward_learner_bridge.h"
#include "reward_node_params.h"
#include "transition_replay.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "reward_node");
  ros::NodeHandle nh, private_nh("~");
  try {
    ros::AsyncSpinner spinner(4);  // a feedback round waits for labels while other calls go on
    spinner.start();
    std::unique_ptr<surf_reward::TransitionReplay> replay;  // subscribed before the configuration arrives
    if (!surf_reward::reward_node_param<std::string>(private_nh, "replay_transitions_topic")
             .empty())
      replay = std::make_unique<surf_reward::TransitionReplay>(nh, private_nh);
    surf_reward::RewardLearnerBridge bridge(nh, private_nh);
    if (!bridge.active()) return 0;
    if (!replay) {
      ros::waitForShutdown();
      return 0;
    }
    replay->start(bridge);
    while (ros::ok() && !replay->finished()) ros::WallDuration(0.2).sleep();
    const bool failed = replay->failed();
    replay.reset();  // its thread calls into the bridge: stopped first
    return failed ? 2 : 0;
  } catch (const std::exception& e) {
    ROS_FATAL("reward_node: %s", e.what());
    return 1;
  }
}
