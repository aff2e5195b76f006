<?xml version="1.0"?>
<package format="2">
  <name>surf_agent</name>
  <version>0.1.0</version>
  <description>SAC agent node: PEBBLE pre-training, relabelling on each new reward model, evaluation episodes.</description>
  <maintainer email="surf-maintainers@example.org">SURF ROS maintainers</maintainer>
  <license>MIT</license>

  <buildtool_depend>catkin</buildtool_depend>
  <depend>roscpp</depend>
  <depend>rosbag</depend>
  <depend>topic_tools</depend>
  <depend>std_msgs</depend>
  <depend>surf_msgs</depend>
  <depend>surf_core</depend>
  <depend>surf_sim</depend>
  <depend>surf_reward</depend>
  <test_depend>rostest</test_depend>
</package>
