// experiment_driver: runs one whole experiment (sac / pebble / surf) in this process and reports it on ROS
// topics and in a bag; the launch ends when it does (required="true").
#include <ros/ros.h>

#include <exception>

#include "experiment_driver.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "experiment_driver");
  ros::NodeHandle nh, private_nh("~");
  try {
    surf_agent::ExperimentDriver driver(nh, private_nh);
    return driver.run();
  } catch (const std::exception& e) {
    ROS_FATAL("experiment_driver: %s", e.what());
    return 2;
  }
}
