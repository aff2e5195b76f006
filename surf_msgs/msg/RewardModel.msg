# A versioned snapshot of the reward ensemble, published (latched) by the reward learner after each trained
# feedback round, and by the offline trainer's checkpoints. Receivers load `data` with RewardEnsemble::load.
std_msgs/Header header
uint32 version            # 1, 2, ... in training order (0: the untrained initial model)
uint32 feedback_round     # the 0-based round after which it was trained
uint64 step               # environment step of that round
string task               # the task it was trained on, e.g. walker-walk
uint32 obs_dim
uint32 action_dim
string format             # "surf_core/reward_ensemble": the bytes of a RewardEnsemble checkpoint file
uint8[] data
