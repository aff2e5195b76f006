# Parameters of surf_teacher/scripted_teacher_node (private namespace ~). This file is the only source of defaults.
preset: oracle                 # B-Pref teacher: oracle|noisy|myopic|mistake|skip|equal
teacher_id: oracle             # written into every label
threshold_double_multiplication: true   # reference quirk: skip/equal thresholds margin*eps^2 after the first round
skip_recomputes_whole_segment: true     # SURF quirk: after the skip filter, sums over the whole segment
seed: 12345                    # random draws of noisy / mistake teachers
resend_period: 0.5             # [s] between resends of labels that were not acknowledged
queries_topic: /surf/queries   # QueryRound messages from the reward learner
submit_service: /surf/submit_labels
