# Parameters of surf_sim/sim_node (private namespace ~). Defaults below are the node's own.
task: walker-walk       # task served: walker-stand|walker-walk|walker-run|cheetah-run|quadruped-walk|quadruped-run
publish_clock: true     # publish /clock with the simulated time (set use_sim_time to follow it)
