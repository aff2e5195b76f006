cmake_minimum_required(VERSION 3.10)
project(surf_sim)

find_package(catkin REQUIRED COMPONENTS roscpp surf_msgs surf_core)
catkin_package(CATKIN_DEPENDS roscpp surf_msgs surf_core)
