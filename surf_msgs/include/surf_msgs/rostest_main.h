// The main of every rostest gtest node in the graph's packages (header only, for test binaries). Run by hand,
// without a ROS master, such a binary used to wait for one forever, as roscpp does; it now fails at once and
// says how to run it.
#pragma once

#include <gtest/gtest.h>
#include <ros/ros.h>

#include <iostream>
#include <memory>

namespace surf_msgs {

// spinner_threads > 0: an AsyncSpinner with that many threads serves the node's callbacks during the tests.
inline int rostest_main(int argc, char** argv, const char* node, int spinner_threads = 0) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, node);
  if (!ros::master::check()) {
    std::cerr << node << ": no ROS master at " << ros::master::getURI()
              << ": this is a rostest's test node; run it with its launch file (rostest <package> <file>.test) "
                 "or through the test suite (catkin run_tests)\n";
    return 2;
  }
  std::unique_ptr<ros::AsyncSpinner> spinner;
  if (spinner_threads > 0) {
    spinner = std::make_unique<ros::AsyncSpinner>(spinner_threads);
    spinner->start();
  }
  return RUN_ALL_TESTS();
}

}  // namespace surf_msgs
