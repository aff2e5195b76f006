# One observation frame of a pixel run's training episode (observation = pixels), published by the agent on
# /surf/frames and recorded in run.bag (record_frames). Each episode has its reset frame (agent_step 0) and one
# frame after each agent step; with the frame stack size of /surf/config they rebuild every stack the agent saw
# (the stack after a reset is the reset frame repeated). The transition of run step s (/surf/transitions) was
# taken on the stack ending with the frame of step s, and its next stack ends with the frame of step s + 1.
uint64 step              # agent steps the run had taken when the frame was drawn
uint32 episode           # 0-based training episode
uint32 agent_step        # agent steps taken in the episode when the frame was drawn (0: the reset frame)
sensor_msgs/Image image  # rgb8, size x size, row 0 the top (black when the physics diverged)
