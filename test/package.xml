<?xml version="1.0"?>
<package format="2">
  <name>surf_integration_tests</name>
  <version>0.1.0</version>
  <description>Integration tests of the whole graph (rostest), fixtures, and learning / benchmark drivers.</description>
  <maintainer email="surf-maintainers@example.org">SURF ROS maintainers</maintainer>
  <license>MIT</license>

  <buildtool_depend>catkin</buildtool_depend>
  <depend>roscpp</depend>
  <depend>surf_msgs</depend>
  <depend>surf_core</depend>
  <depend>surf_sim</depend>
  <depend>surf_agent</depend>
  <depend>surf_reward</depend>
  <depend>surf_teacher</depend>
  <depend>rosbag</depend>
  <test_depend>rostest</test_depend>
  <test_depend>rospy</test_depend>
  <test_depend>xvfb</test_depend>
</package>
