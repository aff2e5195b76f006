// agent_node: the SAC agent of the split graph (schedule, SAC, replay buffer, evaluation) with sim_node as its
// simulator and reward_node as its reward learner; the launch ends when it does (required="true").
#include <ros/ros.h>
#include <surf_msgs/node_support.h>

#include <exception>
#include <string>

#include "experiment_driver.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "agent_node");
  ros::NodeHandle nh, private_nh("~");
  try {
    surf_agent::ExperimentDriver driver(nh, private_nh);
    return driver.run();
  } catch (const std::exception& e) {
    // Ctrl-C reaches every node of the launch at once: a call to a node that stopped first fails mid-step. That is
    // an interruption (exit 1, as the driver's own), not an error; no checkpoint of a half-done step is written.
    if (!ros::ok()) {
      surf_msgs::warn_even_at_shutdown(std::string("agent_node: shut down mid-step (") + e.what() +
                                       "); no checkpoint at the stop, a resume starts from the last one");
      return 1;
    }
    ROS_FATAL("agent_node: %s", e.what());
    return 2;
  }
}
