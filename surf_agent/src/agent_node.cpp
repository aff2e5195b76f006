// agent_node: the SAC agent of the split graph (schedule, SAC, replay buffer, evaluation) with sim_node as its
// simulator and reward_node as its reward learner; the launch ends when it does (required="true").
#include <ros/ros.h>

#include <exception>

#include "experiment_driver.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "agent_node");
  ros::NodeHandle nh, private_nh("~");
  try {
    surf_agent::ExperimentDriver driver(nh, private_nh);
    return driver.run();
  } catch (const std::exception& e) {
    ROS_FATAL("agent_node: %s", e.what());
    return 2;
  }
}
