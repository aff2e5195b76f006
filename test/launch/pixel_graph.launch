<!-- The graph of test/scripts/pixel_resume_test.py: DrQ-v2 from sim_node's frames with the tiny settings of
     graph_pixel_sac.test, checkpoints every 500 agent steps, status every 20 ms (so that the test kills where it
     means to), and the bag without frames (record_frames:=false). -->
<launch>
  <arg name="results_dir" />
  <arg name="run_name" />
  <arg name="pixel_set" value="steps=1500 schedule.seed_steps=100 schedule.eval_every=500 schedule.eval_episodes=1 schedule.checkpoint_every=500 pixels.size=32 pixels.filters=8 pixels.feature_dim=8 pixels.hidden=32 pixels.batch=16 pixels.shift_pad=2 pixels.replay_capacity=2000" />
  <include file="$(dirname)/../../launch/experiment.launch">
    <arg name="preset" value="smoke" />
    <arg name="method" value="sac" />
    <arg name="observation" value="pixels" />
    <arg name="precision" value="fp32" />
    <arg name="seed" value="5" />
    <arg name="set" value="$(arg pixel_set)" />
    <arg name="results_dir" value="$(arg results_dir)" />
    <arg name="run_name" value="$(arg run_name)" />
    <arg name="commit" value="test" />
    <arg name="required" value="false" />
    <arg name="record_frames" value="false" />
  </include>
  <param name="/agent_node/status_period" value="0.02" />
</launch>
