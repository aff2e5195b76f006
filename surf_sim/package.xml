<?xml version="1.0"?>
<package format="2">
  <name>surf_sim</name>
  <version>0.1.0</version>
  <description>MuJoCo simulator node: lock-step environment server, /clock, tf2 body frames, segment rendering service.</description>
  <maintainer email="surf-maintainers@example.org">SURF ROS maintainers</maintainer>
  <license>MIT</license>

  <buildtool_depend>catkin</buildtool_depend>
  <depend>roscpp</depend>
  <depend>std_msgs</depend>
  <depend>rosgraph_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>tf2_ros</depend>
  <depend>surf_msgs</depend>
  <depend>surf_core</depend>
  <test_depend>rostest</test_depend>
</package>
