# What the reward learner is doing inside a feedback round, for progress displays (the agent's progress line, the
# human teacher GUI): published at most every ~progress_period seconds while a round waits for its teacher or
# trains the reward model, and once when each stage begins. Nothing in the run depends on it.
std_msgs/Header header
uint32 feedback_round      # 0-based
uint32 rounds_planned      # of the whole run (the schedule; for "round 3/10")
uint8 STAGE_TEACHER=0      # queries are out, answers coming in
uint8 STAGE_TRAINING=1     # all answers in, the reward model trains
uint8 stage
uint32 asked               # queries of the round
uint32 answered            # answers stored so far
uint64 steps_done          # STAGE_TRAINING: reward-model Adam steps done
uint64 steps_planned       #   and planned (PEBBLE's early stop may end sooner)
float64 accuracy           # STAGE_TRAINING: running training accuracy (NaN before the first step)
float64 stage_seconds      # wall time since the stage began
float64 eta_seconds        # STAGE_TRAINING: remaining at the rate so far (NaN when unknown)
