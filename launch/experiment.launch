<!--
  One complete experiment: SAC with the true reward, PEBBLE or SURF on a DMControl-style MuJoCo task.
  graph:=true (default): the split ROS graph - sim_node (MuJoCo, /clock, tf, render service), agent_node (schedule,
  SAC, replay buffer, evaluation; required, so the launch ends with the run), reward_node (pebble / surf: episode
  store, queries, training, reward models) and a teacher node (scripted B-Pref, the human GUI, or none for an
  external teacher), and agent_node writes every topic into <run folder>/run.bag.
  observation:=pixels: no reward_node (agent_node learns the pixel reward); the GUI for teacher:=human only.
  graph:=false: everything in the experiment_driver process (scripted teacher only; the driver writes the bag).
  Results: <results_dir>/<run>/ holds config.yaml, eval.csv, train.csv, feedback.csv, run.bag and checkpoint/.
  Every empty argument means "the default of launch/config/experiment.yaml" (the single source of defaults).
  Example: roslaunch launch/experiment.launch task:=cheetah-run method:=pebble preset:=fast seed:=2
-->
<launch>
  <arg name="task" default="" doc="walker-stand|walker-walk|walker-run|cheetah-run|quadruped-walk|quadruped-run|mw-window-open|mw-door-open|mw-button-press|mw-drawer-open|mw-sweep-into|mw-hammer (yaml: walker-walk)" />
  <arg name="method" default="" doc="sac (true reward) | pebble | surf | qpa | ppe | surf_qpa | surf_ppe | pebble_qpa_nostop | pebble_ppe_nostop | pebble_qpa_gap (presets of options; any methods.surf_NAME / pebble_NAME of the yaml; docs/beyond_surf.md, docs/ppe.md; the graph refuses ppe.ext) (yaml: surf)" />
  <arg name="budget" default="" doc="total queries over the run (yaml: 100; quadruped 1000)" />
  <arg name="per_round" default="" doc="queries per feedback round (yaml: 10; quadruped 100)" />
  <arg name="steps" default="" doc="environment steps (yaml: 500000; cheetah, quadruped 1000000)" />
  <arg name="seed" default="" doc="run seed (yaml: 12345)" />
  <arg name="preset" default="" doc="paper | fast | smoke (yaml default_preset: fast)" />
  <arg name="interval" default="" doc="steps between feedback rounds (yaml: 20000; quadruped 30000)" />
  <arg name="set" default="" doc="other config keys, space-separated key=value, e.g. set:='feedback.segment=40 surf.tda=false'" />
  <arg name="precision" default="" doc="auto | fp32 | bf16 (yaml: auto)" />
  <arg name="graph" default="true" doc="true: separate simulator / agent / reward / teacher nodes; false: one process" />
  <arg name="teacher" default="scripted" doc="scripted (B-Pref node; pixel runs: the B-Pref teacher of teacher_preset inside agent_node) | human (GUI, needs a display) | external (no teacher node: any node speaking SubmitLabels answers)" />
  <arg name="teacher_preset" default="" doc="oracle|noisy|myopic|mistake|skip|equal (yaml: oracle)" />
  <arg name="feedback" default="sync" doc="sync (the agent waits for each round, as the paper) | async (keeps training while the teacher labels; for humans)" />
  <arg name="teacher_id" default="human" doc="teacher:=human: your name, written into every label" />
  <arg name="record" default="true" doc="record every topic into the run's run.bag" />
  <arg name="observation" default="" doc="states | pixels (DrQ-v2 from 84x84 frames sim_node renders; pebble, surf and qpa learn their pixel reward inside agent_node, no reward_node: teacher:=scripted is the perfect teacher in agent_node, human starts the GUI on agent_node's queries, external leaves them to an outside node; feedback sync only) (yaml: states)" />
  <arg name="record_frames" default="true" doc="observation:=pixels: record the frames (/surf/frames, ~21 kB per agent step) into run.bag; false: transitions without frames" />
  <arg name="results_dir" default="" doc="parent folder of the run folder (yaml: results, relative to the working directory)" />
  <arg name="run_name" default="" doc="run folder name (default: task-method-sSEED-UTCtime)" />
  <arg name="commit" default="unknown" doc="source commit recorded with the run (scripts/experiment passes git's)" />
  <arg name="required" default="true" doc="end the whole launch when the agent ends (tests set false)" />
  <arg name="reward_model" default="" doc="a run or train_offline folder: its reward model is the learner's initial one (e.g. with budget:=0 the agent learns from it alone)" />
  <arg name="rviz" default="false" doc="open rviz on the tf frames of the simulated bodies" />
  <arg name="resume" default="" doc="a run folder: continue that run from its checkpoint (every node restarts; reward_node replays its journal; the other run arguments are not used, but pass method:=sac for a sac run)" />
  <arg name="sim" default="true" doc="start sim_node here; false: it runs elsewhere (launch/sim_node.launch on another machine)" />

  <!-- oneDNN's OpenMP threads: passive waiting is up to 1.6x faster on a shared machine (docs/nn.md). -->
  <env name="OMP_WAIT_POLICY" value="passive" />

  <!-- The agent (or the in-process driver): it resolves the configuration and publishes it on /surf/config. -->
  <arg name="agent_type" value="$(eval 'agent_node' if str(graph).lower() == 'true' else 'experiment_driver')" />
  <node pkg="surf_agent" type="$(arg agent_type)" name="$(arg agent_type)" required="$(arg required)" output="screen">
    <rosparam command="load" file="$(find surf_agent)/config/$(arg agent_type).yaml" />
    <param name="config" value="$(dirname)/config/experiment.yaml" />
    <param name="task" type="str" value="$(arg task)" />
    <param name="method" type="str" value="$(arg method)" />
    <param name="budget" type="str" value="$(arg budget)" />
    <param name="per_round" type="str" value="$(arg per_round)" />
    <param name="interval" type="str" value="$(arg interval)" />
    <param name="set" type="str" value="$(arg set)" />
    <param name="steps" type="str" value="$(arg steps)" />
    <param name="seed" type="str" value="$(arg seed)" />
    <param name="precision" type="str" value="$(arg precision)" />
    <param name="teacher" type="str" value="$(arg teacher)" />
    <param name="teacher_preset" type="str" value="$(arg teacher_preset)" />
    <param name="commit" type="str" value="$(arg commit)" />
    <param if="$(arg graph)" name="feedback" type="str" value="$(arg feedback)" />
    <!-- in process the driver writes run.bag; in the graph the agent also records the other nodes' topics into it -->
    <param name="record_bag" value="$(arg record)" />
    <param name="record_frames" value="$(arg record_frames)" />
    <param name="observation" type="str" value="$(arg observation)" />
    <param if="$(eval preset != '')" name="preset" type="str" value="$(arg preset)" />
    <param if="$(eval results_dir != '')" name="results_dir" type="str" value="$(arg results_dir)" />
    <param if="$(eval run_name != '')" name="run_name" type="str" value="$(arg run_name)" />
    <param if="$(eval resume != '')" name="resume" type="str" value="$(arg resume)" />
  </node>

  <group if="$(arg graph)">
    <!-- The simulator serves the task of /surf/config (task ""). -->
    <include if="$(arg sim)" file="$(dirname)/sim_node.launch" />

    <!-- The reward learner (pebble / surf only); its settings come from /surf/config. -->
    <node if="$(eval method != 'sac' and observation != 'pixels')" pkg="surf_reward" type="reward_node" name="reward_node" output="screen"
          respawn="true" respawn_delay="1">
      <rosparam command="load" file="$(find surf_reward)/config/reward_node.yaml" />
      <param name="send_true_rewards" value="$(eval teacher == 'scripted')" />
      <param name="initial_model" type="str" value="$(arg reward_model)" />
    </node>

    <!-- The teacher. The scripted one takes preset and seed from /surf/config and draws round r's labels from
         teacher_round_seed(seed, r), as in process. -->
    <node if="$(eval method != 'sac' and observation != 'pixels' and teacher == 'scripted')" pkg="surf_teacher" type="scripted_teacher_node"
          name="scripted_teacher" output="screen" respawn="true" respawn_delay="1">
      <rosparam command="load" file="$(find surf_teacher)/config/scripted_teacher.yaml" />
    </node>
    <!-- teacher:=human: the GUI, for state runs (reward_node's queries) and pixel runs (agent_node's) alike. -->
    <include if="$(eval method != 'sac' and teacher == 'human')" file="$(dirname)/human_teacher.launch">
      <arg name="teacher_id" value="$(arg teacher_id)" />
    </include>

    <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" />
  </group>
</launch>
