<?xml version="1.0"?>
<package format="2">
  <name>surf_teacher</name>
  <version>0.1.0</version>
  <description>Teacher nodes: scripted B-Pref teachers and the human GUI teacher.</description>
  <maintainer email="surf-maintainers@example.org">SURF ROS maintainers</maintainer>
  <license>MIT</license>

  <buildtool_depend>catkin</buildtool_depend>
  <depend>roscpp</depend>
  <depend>surf_msgs</depend>
  <depend>surf_core</depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>python3-pyqt5</exec_depend>
  <test_depend>rostest</test_depend>
  <test_depend>xvfb</test_depend>
  <test_depend>python3-numpy</test_depend>
  <test_depend>surf_sim</test_depend>
</package>
