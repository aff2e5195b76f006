// sim_node: serves one MuJoCo task in lock-step (~info, ~reset, ~step services) and publishes /clock.
#include <ros/ros.h>

#include <exception>

#include "sim_server.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "sim_node");
  ros::NodeHandle nh, private_nh("~");
  try {
    surf_sim::SimServer server(nh, private_nh);
    ros::spin();
  } catch (const std::exception& e) {
    ROS_FATAL("sim_node: %s", e.what());
    return 1;
  }
  return 0;
}
