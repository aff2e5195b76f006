# Catkin workspace entry point: the repository root is the source space (see README, "Build").
# Plain `cmake -S . -B build` and `catkin_make --source .` both start here.
cmake_minimum_required(VERSION 3.10)
project(surf_workspace NONE)  # catkin's toplevel.cmake declares the real project
include(/usr/share/catkin/cmake/toplevel.cmake)
