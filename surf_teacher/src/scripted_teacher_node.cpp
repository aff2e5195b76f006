// scripted_teacher_node: answers the reward learner's query rounds with a B-Pref scripted teacher.
#include <ros/ros.h>

#include <exception>

#include "scripted_teacher_bridge.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "scripted_teacher");
  ros::NodeHandle nh, private_nh("~");
  try {
    surf_teacher::ScriptedTeacherBridge bridge(nh, private_nh);
    ros::spin();
  } catch (const std::exception& e) {
    ROS_FATAL("scripted_teacher: %s", e.what());
    return 1;
  }
  return 0;
}
