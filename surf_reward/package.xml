<?xml version="1.0"?>
<package format="2">
  <name>surf_reward</name>
  <version>0.1.0</version>
  <description>Reward learner node: episode store, query sampling, SURF/PEBBLE training, reward-model snapshots; offline bag trainer.</description>
  <maintainer email="surf-maintainers@example.org">SURF ROS maintainers</maintainer>
  <license>MIT</license>

  <buildtool_depend>catkin</buildtool_depend>
  <depend>roscpp</depend>
  <depend>surf_msgs</depend>
  <depend>rosbag</depend>
  <depend>std_msgs</depend>
  <depend>surf_core</depend>
  <depend>surf_sim</depend>
  <test_depend>rostest</test_depend>
</package>
