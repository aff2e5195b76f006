# Parameters of surf_sim/sim_node (private namespace ~). Defaults below are the node's own: every one is
# required (the node has no defaults in code and stops with a message naming a missing one).
task: walker-walk       # task served: walker-stand|walker-walk|walker-run|cheetah-run|quadruped-walk|quadruped-run;
                        #   "" = the task of the run's resolved configuration on config_topic (the launch's way)
config_topic: /surf/config  # std_msgs/String published (latched) by agent_node; read only when task is ""
config_timeout: 120.0   # [s] to wait for it (0: forever)
publish_clock: true     # publish /clock with the simulated time (set use_sim_time to follow it)

# tf2 body frames: the world pose of every MuJoCo body of the task (not the world body itself), sent on /tf
# from the ~reset and ~step calls, stamped with the /clock time, at tf_rate per second of SIMULATED time.
tf_rate: 20.0           # [Hz of simulated time]; 0 disables the frames (nothing is advertised)
tf_parent_frame: world  # parent frame of every body frame
tf_child_prefix: ""     # child frame = prefix + body name, e.g. "torso" (or "sim/torso" with prefix "sim/")

# ~render (surf_msgs/RenderSegment): rgb8 images of given states, drawn on a separate task object with the
# core's OSMesa renderer, so the stepped simulation is never disturbed.
render_width: 256       # [px] default image width, used when a request says 0
render_height: 256      # [px] default image height, used when a request says 0
render_camera: side     # default camera, used when a request names none (every task model has `side`,
                        # which tracks the torso)
render_fast_look: true  # true: no shadows/reflections/skybox/MSAA (about 10x faster under software GL)
render_max_size: 1024   # [px] largest width or height a request may ask for (bigger ones are refused)
render_max_states: 200  # most states per request (200 frames at 1024x1024 are 630 MB of images)
render_max_renderers: 4 # renderers (size x camera combinations) kept alive between calls (each takes
                        # 0.1-0.2 s to make: an OSMesa context)
