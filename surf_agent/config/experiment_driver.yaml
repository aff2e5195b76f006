# Parameters of surf_agent/experiment_driver (private namespace ~). The experiment's own defaults live in
# launch/config/experiment.yaml; here only how the driver runs it. Empty override values mean "as in the yaml".
preset: ""                   # paper | fast | smoke; "" = default_preset of launch/config/experiment.yaml (fast)
overrides: []                # extra "key=value" settings, e.g. ["surf.tda=false"]
results_dir: ""              # parent folder of the run folder ("" = the yaml's results_dir, relative to ROS's cwd)
run_name: ""                 # run folder name ("" = <task>-<method>-s<seed>-<UTC time>)
resume: ""                   # continue a run from its checkpoint: a run folder (its config.yaml; the arguments
                             #   above are not used), or "auto" (results_dir/run_name if it has a checkpoint,
                             #   else a new run); docs/ros_graph.md "When a node dies"
record_bag: true             # write every published message into <run folder>/run.bag
record_frames: true          # observation = pixels: also /surf/frames (one rgb8 frame per agent step and
                             #   one per reset, ~21 kB each at 84x84) into run.bag; false leaves them out
status_period: 1.0           # [s] between ExperimentStatus messages
commit: unknown              # source commit recorded with the run (scripts/experiment passes git's)
graph: false                 # false: simulator, reward learner and scripted teacher in this process
teacher: scripted            # only the scripted teacher runs in process (human / external need agent_node)
