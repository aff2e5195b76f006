# Parameters of surf_teacher/scripted_teacher_node (private namespace ~). This file is the only source of defaults.
from_run_config: true          # true: preset, seed and threshold quirk are the run's (the agent's latched
                               #   /surf/config: feedback.teacher, seed, feedback.teacher_threshold_quirk), so
                               #   every node of a run agrees; false: the three values below
config_topic: /surf/config
config_timeout: 120.0          # [s] to wait for /surf/config (0: forever)
preset: oracle                 # (from_run_config false) B-Pref teacher: oracle|noisy|myopic|mistake|skip|equal
teacher_id: ""                 # written into every label; "" = the preset's name
threshold_double_multiplication: true   # (from_run_config false) reference quirk: skip/equal thresholds margin*eps^2 after the first round
skip_recomputes_whole_segment: true     # SURF quirk: after the skip filter, sums over the whole segment
seed: 12345                    # (from_run_config false) the run seed: round r draws from teacher_round_seed(seed, r)
resend_period: 0.5             # [s] between resends of labels that were not acknowledged
queries_topic: /surf/queries   # QueryRound messages from the reward learner
submit_service: /surf/submit_labels
fault_exit_after_labels: 0     # tests only: > 0 delivers that many labels of a round and exits as if killed,
fault_marker: ""               #   once (this file is created then); the restart rostest uses it with respawn
answer_delay: 0.0              # tests only: [s, wall] each round's labels are held this long (a slow teacher)
