# PPE's Morse coverage network (docs/ppe.md "Through the ROS graph"), published (latched) by reward_node with each
# reward model from version 1 on when ppe.morse is set: the agent's EXT installs it together with the RewardModel
# of the same version. A new type beside RewardModel, so RewardModel's MD5 (and old bags) stay as they were.
std_msgs/Header header
uint32 model_version          # the RewardModel trained in the same round (1, 2, ...)
uint32 feedback_round         # the 0-based round after which both were trained (model_version - 1)
uint64 step                   # environment step of that round
string task                   # e.g. walker-walk
uint32 obs_dim
uint32 action_dim
int64 iterations              # Adam steps the network has had (0: untrained, EXT keeps the actor's sample)
uint64 reward_model_checksum  # FNV-1a 64 of that RewardModel's data: the agent pairs the two by it
string format                 # "surf_core/morse_network": the fields of MorseNetwork::write
uint64 checksum               # FNV-1a 64 of data (a damaged payload is refused)
uint8[] data
