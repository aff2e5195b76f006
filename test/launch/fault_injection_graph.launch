<!-- The graph of test/scripts/fault_injection_test.py: a smoke SURF run in fp32 whose agent sends transitions in
     batches of 100, so that reward_node holds steps past the agent's checkpoints when the agent is killed. -->
<launch>
  <arg name="results_dir" />
  <arg name="run_name" />
  <arg name="required" default="true" />
  <arg name="resume" default="" />
  <include file="$(dirname)/../../launch/experiment.launch">
    <arg name="preset" value="smoke" />
    <arg name="method" value="surf" />
    <arg name="precision" value="fp32" />
    <arg name="seed" value="5" />
    <arg name="set" value="schedule.checkpoint_every=500" />
    <arg name="results_dir" value="$(arg results_dir)" />
    <arg name="run_name" value="$(arg run_name)" />
    <arg name="commit" value="test" />
    <arg name="required" value="$(arg required)" />
    <arg name="resume" value="$(arg resume)" />
  </include>
  <!-- after the include: overrides the yaml's value -->
  <param name="/agent_node/transition_batch" value="100" />
</launch>
