# One environment step of a training run. The agent publishes every transition on /surf/transitions (for the
# bag) and hands them, in step order, to the reward learner through the acknowledged AddTransitions service.
# `obs` is the observation the action was taken in; `state` is the simulator state at `obs` (for rendering).
std_msgs/Header header
uint32 episode            # 0-based training episode of the run
uint32 episode_step       # 0-based step within the episode
uint64 step               # 0-based environment step of the run
float32[] obs             # obs_dim
float32[] action          # action_dim, each in [-1, 1]
float32[] next_obs        # obs_dim
float64 true_reward       # the task's reward for this step
float32 model_reward      # the reward the agent stored (r_hat of the current model; = true_reward for sac)
bool success              # task-defined success (always false on the DMC tasks)
bool time_limit           # the episode reached its time limit with this step
bool done                 # the episode ended with this step (time limit or divergence)
SimState state            # simulator state at `obs`, before the action (may be empty: not rendered then)
