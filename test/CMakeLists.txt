cmake_minimum_required(VERSION 3.10)
project(surf_integration_tests)

find_package(catkin REQUIRED COMPONENTS roscpp surf_msgs surf_core)
catkin_package()
