<!-- teacher:=human end to end, shared by graph_human_*.test: the real graph (agent_node, sim_node, reward_node) for
     a smoke run of the given method and task, and the test script, which starts the real GUI under its own Xvfb
     (keys through its test hook) and checks the labels. -->
<launch>
  <arg name="method" default="surf" />
  <arg name="task" default="" doc="empty: the yaml's (walker-walk)" />
  <arg name="set" default="" doc="experiment.launch set:= (space-separated key=value)" />
  <arg name="pool" default="0" doc="feedback.pool set by `set`: the test checks every query comes from the latest `pool` complete episodes (0: no check)" />
  <arg name="screenshot" default="false" doc="the test saves the GUI with its clips at the first query and checks the clips show a scene" />
  <arg name="render_size" default="96" doc="the GUI's clip renders (px)" />
  <arg name="folder" value="$(optenv ROS_HOME /tmp)/graph_test" />
  <arg name="run" value="$(anon human)" />
  <include file="$(dirname)/../../launch/experiment.launch">
    <arg name="preset" value="smoke" />
    <arg name="method" value="$(arg method)" />
    <arg name="task" value="$(arg task)" />
    <arg name="set" value="$(arg set)" />
    <arg name="teacher" value="external" />  <!-- no GUI from the launch: the test starts it under Xvfb -->
    <arg name="record" value="false" />
    <arg name="results_dir" value="$(arg folder)" />
    <arg name="run_name" value="$(arg run)" />
    <arg name="commit" value="test" />
    <arg name="required" value="false" />
  </include>
  <param name="/reward_node/send_true_rewards" value="false" />
  <rosparam ns="human_teacher" command="load" file="$(find surf_teacher)/config/human_teacher.yaml" />
  <param name="human_teacher/teacher_id" value="tester" />
  <param name="human_teacher/test_hooks" value="true" />
  <param name="human_teacher/grace_period" value="0.3" />
  <param name="human_teacher/render_width" value="$(arg render_size)" />
  <param name="human_teacher/render_height" value="$(arg render_size)" />
  <test test-name="human_teacher_run" pkg="surf_integration_tests" type="human_teacher_run_test.py" time-limit="400.0">
    <param name="run_folder" value="$(arg folder)/$(arg run)" />
    <param name="pool" value="$(arg pool)" />
    <param name="screenshot" value="$(arg screenshot)" />
  </test>
</launch>
