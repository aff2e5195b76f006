# Parameters of surf_reward/reward_node (private namespace ~). This file is the only source of defaults.
# The experiment's own settings (method, budget, SURF/PEBBLE hyperparameters, seed) are NOT here: the node takes
# them from the agent's latched /surf/config, so every node of a run uses the one resolved configuration.
config_topic: /surf/config          # std_msgs/String: "commit", "run_folder" and the resolved ExperimentConfig
config_timeout: 120.0               # [s] to wait for /surf/config at start (0: forever)
queries_topic: /surf/queries        # QueryRound out (latched), one per feedback round
labels_topic: /surf/labels          # PreferenceLabel out: every label once it is stored (for the bag)
model_topic: /surf/reward_model     # RewardModel out (latched): version 0 (untrained) at start, then one per round
coverage_topic: /surf/coverage_model  # CoverageModel out (latched), ppe.morse only: the Morse network with
                                    #   each RewardModel from version 1 on (the agent's EXT installs the pair)
status_topic: /surf/learner_status  # RewardLearnerStatus out
progress_topic: /surf/learner_progress  # RewardLearnerProgress out: inside a round, the teacher's answers and the
                                    #   reward model's training steps (the agent's progress line, the GUI)
progress_period: 2.0                # [s] at most between progress messages while a round is open or training
submit_service: /surf/submit_labels # SubmitLabels in (teachers)
transitions_service: /surf/add_transitions  # AddTransitions in (the agent)
feedback_service: /surf/feedback_round      # RunFeedbackRound in (the agent)
initial_model: ""                   # a run or train_offline folder (config.yaml + checkpoint/reward.ckpt) whose
                                    #   reward model replaces the random initial one (same architecture); "" = none
send_true_rewards: true             # put the true per-step rewards into queries (scripted teachers need them;
                                    #   the launch sets false for a human teacher, who must not see them)
send_states: true                   # put the simulator states into queries (a human teacher renders them)
status_period: 1.0                  # [s] between status messages
journal: reward_node.journal        # write-ahead journal: transitions, round requests and labels are appended
                                    #   and fsync'ed before they are acknowledged; a restarted node replays it
                                    #   and continues where it was. Relative paths are inside the run folder;
                                    #   "" = no journal (a restart then starts from nothing). With send_states the
                                    #   simulator states go to <journal>.states/<episode>.states instead (one
                                    #   file per episode still in the store; evicted episodes' files deleted)
run_folder: ""                      # "" = the run folder named in /surf/config; a replay writes to its own folder
replay_transitions_topic: ""        # "" = transitions from the agent (transitions_service). A topic (e.g.
                                    #   /surf/transitions) = replay mode: a bag played with `rosbag play --clock`
                                    #   feeds the learner, rounds run at the run's planned steps (needs run_folder
                                    #   and journal ""); see launch/replay.launch
config_overrides: []                # replay mode only: "dotted.key=value" changes to the recorded configuration
                                    #   (e.g. ["surf.threshold=0.95", "method=pebble"]): other reward settings
                                    #   trained on the same experience; not task or feedback.teacher*
replay_queue: 1000000               # [messages] subscription depth: the bag keeps playing while a round trains
replay_batch: 1000                  # transitions per batch into the learner (also at every episode end)
replay_idle_timeout: 30.0           # [s, wall] without a transition and no round open: the bag is over
fault_exit_after_labels: 0          # tests only: > 0 exits (as if killed) after storing that many labels,
fault_marker: ""                    #   before answering, once (this file is created then)
