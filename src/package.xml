<?xml version="1.0"?>
<package format="2">
  <name>surf_core</name>
  <version>0.1.0</version>
  <description>
    ROS-free core of the SURF/PEBBLE tool: dense networks on oneDNN (fp32/bf16), SAC, replay buffer, reward ensemble,
    query samplers, SURF (pseudo-labels + temporal crop), B-Pref scripted teachers, DMControl-style MuJoCo tasks,
    offscreen rendering and the in-process experiment loop. Builds with catkin or with plain CMake.
  </description>
  <maintainer email="surf-maintainers@example.org">SURF ROS maintainers</maintainer>
  <license>MIT</license>

  <buildtool_depend>catkin</buildtool_depend>
  <depend>eigen</depend>
  <build_depend>libmujoco-dev</build_depend>
  <build_depend>libdnnl-dev</build_depend>
  <depend>libpng-dev</depend>
  <depend>yaml-cpp</depend>
  <test_depend>gtest</test_depend>
</package>
