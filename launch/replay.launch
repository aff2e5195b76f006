<!--
  Replays a recorded PEBBLE / SURF run into a live reward_node: rosbag play (publishing the clock) plays the run's
  /surf/config and /surf/transitions; reward_node (replay mode) feeds them to its learner, runs the feedback
  rounds at the run's planned steps (each waited for, as the agent does), a live teacher answers them, and the
  reward models are trained again. With the run's own scripted teacher the models are the recorded run's
  (byte-identical in fp32; rostest graph_replay); swap the teacher to relabel the same experience.
  Output (a new folder): config.yaml + checkpoint/reward.ckpt (loadable as experiment.launch reward_model:=),
  replay.json (outcome and the rounds), reward_node/ (the learner's stores after each round).
  Example: roslaunch launch/replay.launch bag:=results/walker-walk-surf-s1/run.bag out:=results/replay-1
  The recorded run's queries and labels are not replayed (the live teacher gives new ones); the launch ends when
  the replay does (the bag's end, or its last planned round).
-->
<launch>
  <arg name="bag" doc="the recorded run's run.bag (absolute, or relative to the working directory)" />
  <arg name="out" doc="output folder (must not hold a replay yet)" />
  <arg name="teacher" default="scripted" doc="scripted (the run's B-Pref preset) | human (GUI; the bag must hold simulator states, as every run's since 7c0d8e1) | external" />
  <arg name="teacher_id" default="human" doc="teacher:=human: your name, written into every label" />
  <arg name="gui_test_hooks" default="false" doc="teacher:=human, rostest only: the GUI also takes keys from ~test/key" />
  <arg name="rate" default="1.0" doc="rosbag play -r: 1 = the recorded pace; faster is fine while reward_node keeps up (a gap stops the replay)" />
  <arg name="idle_timeout" default="" doc="[s] without a transition (no round open) that end the replay; empty: the yaml's (30)" />
  <arg name="set" default="" doc="changes to the recorded configuration, space-separated dotted.key=value (e.g. 'surf.threshold=0.95 method=pebble'); not task or feedback.teacher*" />
  <arg name="required" default="true" doc="end the whole launch when reward_node ends" />

  <param name="use_sim_time" value="true" />
  <env name="OMP_WAIT_POLICY" value="passive" />

  <node pkg="rosbag" type="play" name="replay_player" output="log"
        args="--clock --wait-for-subscribers --queue=100000 -r $(arg rate) $(arg bag) --topics /surf/config /surf/transitions" />

  <node pkg="surf_reward" type="reward_node" name="reward_node" output="screen" required="$(arg required)">
    <rosparam command="load" file="$(find surf_reward)/config/reward_node.yaml" />
    <param name="replay_transitions_topic" value="/surf/transitions" />
    <param name="run_folder" type="str" value="$(arg out)" />
    <param name="journal" type="str" value="" />
    <param name="send_true_rewards" value="$(eval teacher == 'scripted')" />
    <param if="$(eval idle_timeout != '')" name="replay_idle_timeout" value="$(arg idle_timeout)" />
    <rosparam if="$(eval set != '')" param="config_overrides" subst_value="true">$(eval str(set.split()))</rosparam>
  </node>

  <node if="$(eval teacher == 'scripted')" pkg="surf_teacher" type="scripted_teacher_node" name="scripted_teacher"
        output="screen" respawn="true" respawn_delay="1">
    <rosparam command="load" file="$(find surf_teacher)/config/scripted_teacher.yaml" />
  </node>
  <group if="$(eval teacher == 'human')">
    <include file="$(dirname)/sim_node.launch">  <!-- renders the segments; the bag owns /clock -->
      <arg name="publish_clock" value="false" />
    </include>
    <include file="$(dirname)/human_teacher.launch">
      <arg name="teacher_id" value="$(arg teacher_id)" />
      <arg name="journal" value="$(arg out)/human_labels.journal" />
      <arg name="test_hooks" value="$(arg gui_test_hooks)" />
    </include>
  </group>
</launch>
