# A window of consecutive environment steps of one episode, as shown to a teacher.
# Arrays are row-major: obs has length steps*obs_dim, action has length steps*action_dim.
uint32 episode            # episode index in the run
uint32 start_step         # step of the episode at which the window starts
uint32 steps              # number of steps in the window
uint32 obs_dim
uint32 action_dim
float32[] obs             # observations, steps x obs_dim
float32[] action          # actions in [-1, 1], steps x action_dim
float32[] true_reward     # per-step task reward; filled only for scripted teachers (empty for humans)
SimState[] states         # simulator state at each step, for rendering (may be empty)
