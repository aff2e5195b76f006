<!--
  One complete experiment: SAC with the true reward, PEBBLE or SURF on a DMControl-style MuJoCo task, with the
  B-Pref scripted teacher, in the experiment_driver node (simulator, agent, reward learner and teacher in one
  process). The launch ends when the run does. Results: <results_dir>/<run>/ holds config.yaml, eval.csv,
  train.csv, feedback.csv, run.bag and checkpoint/.
  Every empty argument means "the default of launch/config/experiment.yaml" (the single source of defaults).
  Example: roslaunch launch/experiment.launch task:=cheetah-run method:=pebble preset:=fast seed:=2
-->
<launch>
  <arg name="task" default="" doc="walker-stand|walker-walk|walker-run|cheetah-run|quadruped-walk|quadruped-run (yaml: walker-walk)" />
  <arg name="method" default="" doc="sac (true reward) | pebble | surf (yaml: surf)" />
  <arg name="budget" default="" doc="total queries over the run (yaml: 100; quadruped 1000)" />
  <arg name="per_round" default="" doc="queries per feedback round (yaml: 10; quadruped 100)" />
  <arg name="steps" default="" doc="environment steps (yaml: 500000; cheetah, quadruped 1000000)" />
  <arg name="seed" default="" doc="run seed (yaml: 12345)" />
  <arg name="preset" default="" doc="paper | fast | smoke (surf_agent/config/experiment_driver.yaml: fast)" />
  <arg name="precision" default="" doc="auto | fp32 | bf16 (yaml: auto)" />
  <arg name="teacher" default="scripted" doc="scripted (B-Pref, in the driver); human | external need the split graph, which does not exist yet" />
  <arg name="teacher_preset" default="" doc="oracle|noisy|myopic|mistake|skip|equal (yaml: oracle)" />
  <arg name="record" default="true" doc="write every published message into the run's run.bag" />
  <arg name="results_dir" default="" doc="parent folder of the run folder (yaml: results, relative to the working directory)" />
  <arg name="run_name" default="" doc="run folder name (default: task-method-sSEED-UTCtime)" />
  <arg name="commit" default="unknown" doc="source commit recorded with the run (scripts/experiment passes git's)" />
  <arg name="required" default="true" doc="end the whole launch when the driver ends (tests set false)" />

  <!-- oneDNN's OpenMP threads: passive waiting is up to 1.6x faster on a shared machine (docs/nn.md). -->
  <env name="OMP_WAIT_POLICY" value="passive" />
  <node pkg="surf_agent" type="experiment_driver" name="experiment_driver" required="$(arg required)" output="screen">
    <rosparam command="load" file="$(find surf_agent)/config/experiment_driver.yaml" />
    <param name="config" value="$(dirname)/config/experiment.yaml" />
    <param name="task" type="str" value="$(arg task)" />
    <param name="method" type="str" value="$(arg method)" />
    <param name="budget" type="str" value="$(arg budget)" />
    <param name="per_round" type="str" value="$(arg per_round)" />
    <param name="steps" type="str" value="$(arg steps)" />
    <param name="seed" type="str" value="$(arg seed)" />
    <param name="precision" type="str" value="$(arg precision)" />
    <param name="teacher" type="str" value="$(arg teacher)" />
    <param name="teacher_preset" type="str" value="$(arg teacher_preset)" />
    <param name="record_bag" value="$(arg record)" />
    <param name="commit" type="str" value="$(arg commit)" />
    <param if="$(eval preset != '')" name="preset" type="str" value="$(arg preset)" />
    <param if="$(eval results_dir != '')" name="results_dir" type="str" value="$(arg results_dir)" />
    <param if="$(eval run_name != '')" name="run_name" type="str" value="$(arg run_name)" />
  </node>
</launch>
