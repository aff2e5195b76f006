<?xml version="1.0"?>
<package format="2">
  <name>surf_msgs</name>
  <version>0.1.0</version>
  <description>Messages and services exchanged by the SURF simulator, agent, reward learner and teacher nodes.</description>
  <maintainer email="surf-maintainers@example.org">SURF ROS maintainers</maintainer>
  <license>MIT</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <exec_depend>message_runtime</exec_depend>
  <depend>std_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>roscpp</depend>  <!-- include/surf_msgs/node_support.h -->
  <test_depend>rospy</test_depend>
  <test_depend>rostest</test_depend>
</package>
