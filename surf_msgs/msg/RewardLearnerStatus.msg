# State of the reward learner node, published about once a second and on every change. The counters of refused
# input (malformed transitions or labels, unknown / duplicate / closed-round query ids) never reset during a run.
std_msgs/Header header
uint32 feedback_round         # 0-based index of the open round, or of the next one when none is open
bool round_open               # queries are out and not all answered
uint32 pending_queries        # queries of the open round without a stored label
uint32 total_feedback         # queries asked so far (the budget counts these)
uint32 labelled_feedback      # labels stored so far (skips excluded)
uint32 budget
uint32 model_version          # version of the last published RewardModel (0: none yet)
uint64 transitions_stored     # steps in the learner's data (the next expected step)
uint32 complete_episodes      # in the episode store (at most 100)
uint32 labels_accepted        # stored labels, duplicates of stored labels included
uint32 labels_refused         # unknown or closed-round query ids, a different answer to a stored label, bad fields
uint32 transitions_refused    # batches refused: wrong sizes, NaN / Inf, a gap in the step order
uint32 rounds_refused         # RunFeedbackRound requests refused: wrong step, over the budget, NaN returns, ...
string last_refusal           # the reason of the last refusal (empty when none)
