<!-- The graph of test/scripts/fault_injection_test.py: a smoke SURF (or ~method) run in fp32 whose agent sends transitions in
     batches of 100, so that reward_node holds steps past the agent's checkpoints when the agent is killed, and whose
     teacher holds each round's labels for 1.5 s, so that the test sees round 1 open and kills inside it (without the
     hold a smoke round lasts a few milliseconds on a quiet machine and the test missed it: CI of 2026-12-17). The
     hold delays the labels only; it changes no result. The agent's status comes every 20 ms (not every second), so the
     test sees the steps it kills at: a smoke run does several hundred steps a second on a quiet machine. -->
<launch>
  <arg name="results_dir" />
  <arg name="run_name" />
  <arg name="required" default="true" />
  <arg name="resume" default="" />
  <arg name="method" default="surf" />
  <include file="$(dirname)/../../launch/experiment.launch">
    <arg name="preset" value="smoke" />
    <arg name="method" value="$(arg method)" />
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
  <param name="/scripted_teacher/answer_delay" value="1.5" />
  <param name="/agent_node/status_period" value="0.02" />
</launch>
