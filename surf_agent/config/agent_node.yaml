# Parameters of surf_agent/agent_node (private namespace ~): the SAC agent of the split ROS graph. It owns the
# schedule (spec section 1), SAC, the replay buffer and evaluation; the simulator is sim_node and the reward
# learner reward_node. The experiment's own defaults live in launch/config/experiment.yaml; here only how the
# node runs it. Empty override values mean "as in the yaml".
preset: ""                   # paper | fast | smoke; "" = default_preset of launch/config/experiment.yaml (fast)
overrides: []                # extra "key=value" settings, e.g. ["surf.tda=false"]
results_dir: ""              # parent folder of the run folder ("" = the yaml's results_dir, relative to ROS's cwd)
run_name: ""                 # run folder name ("" = <task>-<method>-s<seed>-<UTC time>)
resume: ""                   # continue a run from its checkpoint: a run folder (its config.yaml; the arguments
                             #   above are not used), or "auto" (results_dir/run_name if it has a checkpoint,
                             #   else a new run); docs/ros_graph.md "When a node dies"
checkpoint_after_round: true # also checkpoint right after every feedback round, so that a resumed agent finds
                             #   reward_node at most one (finished) round ahead
record_bag: true             # write <run folder>/run.bag: this node's messages as published, and record_topics
                             #   of the other nodes (subscribed with deep queues)
record_frames: true          # observation = pixels: also /surf/frames (one rgb8 frame per agent step and
                             #   one per reset, ~21 kB each at 84x84) into run.bag; false leaves them out
status_period: 1.0           # [s] between ExperimentStatus messages
commit: unknown              # source commit recorded with the run (scripts/experiment passes git's)
graph: true                  # the experiment's task is sim_node, its reward learner reward_node
teacher: scripted            # which teacher answers: a state run's reward_node (scripted / human / external node);
                             #   a pixel pebble / surf run: scripted = the perfect teacher in process, human or
                             #   external = this node's queries on queries_topic, answered on submit_service
sim_namespace: /sim_node     # the simulator node's services: <ns>/info, <ns>/reset, <ns>/step
connect_timeout: 120.0       # [s] to wait for the simulator and the reward learner (0: forever)
transitions_service: /surf/add_transitions  # reward_node's AddTransitions
feedback_service: /surf/feedback_round      # reward_node's RunFeedbackRound
model_topic: /surf/reward_model             # reward_node's latched RewardModel
coverage_topic: /surf/coverage_model       # reward_node's latched CoverageModel (ppe.ext: EXT's Morse network,
                             #   installed with the RewardModel of the same version)
transition_batch: 1000       # transitions per acknowledged batch (also sent at every episode end)
feedback: sync               # sync: the agent waits for each round's model (the paper; a seeded run equals the
                             #   in-process one); async: after the first round (always waited for) the agent
                             #   keeps training while the teacher labels, rounds queue in reward_node, and each
                             #   model is installed (and the buffer relabelled) when it arrives - for humans
learner_status_topic: /surf/learner_status  # async: labelled-feedback counts
learner_progress_topic: /surf/learner_progress  # what a synchronous round is doing (teacher answers, reward
                             #   training steps): shown in the progress line while the agent waits
queries_topic: /surf/queries  # pixel runs with teacher human / external: the latched QueryRound of each session
labels_topic: /surf/labels    #   every accepted label (recorded in run.bag)
submit_service: /surf/submit_labels  # SubmitLabels, with reward_node's rules (docs/pixels.md)
pixel_send_true_rewards: false  # pixel runs, teacher external: put the true rewards into the queries (a scripted
                             #   outside teacher needs them; refused with teacher human)
open_rounds_timeout: 0.0     # async: [s] the agent, its steps done, waits for rounds still being answered, so
                             #   that their labels train the final reward model (0: as long as it takes)
record_topics: [/surf/config, /surf/status, /surf/evaluation, /surf/feedback_round, /surf/transitions, /surf/frames,
                /surf/queries, /surf/labels, /surf/reward_model, /surf/coverage_model, /surf/learner_status, /tf]
                             # what run.bag holds (record_bag: true)
