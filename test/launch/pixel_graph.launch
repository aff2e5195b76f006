<!-- The graph of test/scripts/pixel_resume_test.py: by default DrQ-v2 from sim_node's frames with the tiny
     settings of graph_pixel_sac.test, checkpoints every 500 agent steps, status every 20 ms (so that the test kills
     where it means to), and the bag without frames (record_frames:=false). With method:=surf teacher:=external
     and pixel_set:=..., pixel SURF answered by test/scripts/pixel_teacher_node.py (the oracle, from the true
     rewards agent_node may send here). -->
<launch>
  <arg name="results_dir" />
  <arg name="run_name" />
  <arg name="method" default="sac" />
  <arg name="teacher" default="scripted" />
  <arg name="pixel_set" default="steps=1500 schedule.seed_steps=100 schedule.eval_every=500 schedule.eval_episodes=1 schedule.checkpoint_every=500 pixels.size=32 pixels.filters=8 pixels.feature_dim=8 pixels.hidden=32 pixels.batch=16 pixels.shift_pad=2 pixels.replay_capacity=2000" />
  <include file="$(dirname)/../../launch/experiment.launch">
    <arg name="preset" value="smoke" />
    <arg name="method" value="$(arg method)" />
    <arg name="observation" value="pixels" />
    <arg name="precision" value="fp32" />
    <arg name="seed" value="5" />
    <arg name="set" value="$(arg pixel_set)" />
    <arg name="results_dir" value="$(arg results_dir)" />
    <arg name="run_name" value="$(arg run_name)" />
    <arg name="commit" value="test" />
    <arg name="required" value="false" />
    <arg name="record_frames" value="false" />
    <arg name="teacher" value="$(arg teacher)" />
  </include>
  <group if="$(eval teacher == 'external')">
    <param name="/agent_node/pixel_send_true_rewards" value="true" />
    <node pkg="surf_integration_tests" type="pixel_teacher_node.py" name="pixel_teacher" output="screen">
      <param name="mode" value="oracle" />
    </node>
  </group>
  <param name="/agent_node/status_period" value="0.02" />
</launch>
