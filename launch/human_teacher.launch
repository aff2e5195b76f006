<!--
  The human teacher GUI alone (surf_teacher/human_teacher). The experiment launch includes it for teacher:=human.
  Needs a display: a local X session, or `ssh -X` (see docs/human_teacher.md).
  Example: roslaunch launch/human_teacher.launch teacher_id:=alice journal:=/tmp/run/human_labels.journal
-->
<launch>
  <arg name="teacher_id" default="human" doc="your name, written into every label" />
  <arg name="journal" default="" doc="journal file (results folder/human_labels.journal); empty: the yaml's" />
  <arg name="render_service" default="" doc="RenderSegment service of the simulator node; empty: the yaml's" />
  <arg name="hold_until_round_answered" default="" doc="true|false; empty: the yaml's (true)" />
  <arg name="grace_period" default="" doc="[s] undo window after the round's last answer; empty: the yaml's" />
  <arg name="required" default="false" doc="end the whole launch when the window is closed" />
  <arg name="test_hooks" default="false" doc="rostest only: also take key presses from ~test/key" />

  <node pkg="surf_teacher" type="human_teacher" name="human_teacher" output="screen" required="$(arg required)">
    <rosparam command="load" file="$(find surf_teacher)/config/human_teacher.yaml" />
    <param name="teacher_id" type="str" value="$(arg teacher_id)" />
    <param if="$(eval journal != '')" name="journal_path" type="str" value="$(arg journal)" />
    <param if="$(eval render_service != '')" name="render_service" type="str" value="$(arg render_service)" />
    <param if="$(eval hold_until_round_answered != '')" name="hold_until_round_answered"
           value="$(arg hold_until_round_answered)" />
    <param if="$(eval grace_period != '')" name="grace_period" value="$(arg grace_period)" />
    <param name="test_hooks" value="$(arg test_hooks)" />
  </node>
</launch>
