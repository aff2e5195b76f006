# Parameters of surf_teacher/human_teacher (private namespace ~). This file is the only source of defaults.
teacher_id: human              # written into every label (launch: teacher_id:=<your name>)
journal_path: ""               # append-only JSON lines; "" = <run folder>/human_labels.journal (the run folder
                               #   named in the agent's latched /surf/config); relative paths are relative to
                               #   the node's working directory (ROS_HOME under roslaunch)
queries_topic: /surf/queries   # latched QueryRound messages from the reward learner
learner_status_topic: /surf/learner_status   # RewardLearnerStatus (budget, open round, model version)
learner_progress_topic: /surf/learner_progress  # RewardLearnerProgress (the round's answers, the reward training steps)
submit_service: /surf/submit_labels          # SubmitLabels: labels go here and are resent until acknowledged
render_service: /sim_node/render             # RenderSegment of the simulator node (SimState[] -> rgb8 images)
render_width: 320              # [px] size of each clip; 0: the render service's default
render_height: 320
camera: ""                     # camera of the task model; "": the task's default camera
show_label_window_only: true   # show only the steps the teacher judges (label_window_start/_steps of the query)
fallback_frame_period: 0.025   # [s] per frame at 1x when the states carry no usable times (walker: 0.025)
grace_period: 3.0              # [s] an answer can be undone until this long after the round's last answer
hold_until_round_answered: true  # true: send a round's answers only when all its queries are answered
                               #   (undo works across the whole round); false: send each answer after grace_period
resend_period: 1.0             # [s] between resends of labels the learner has not acknowledged
service_timeout: 2.0           # [s] to wait for the render / submit services before reporting them unreachable
prefetch_queries: 2            # queries rendered ahead of the current one
render_retry_period: 3.0       # [s] before a failed render of the current query is tried again
test_hooks: false              # true: accept key presses on ~test/key (std_msgs/String); for the rostest only
