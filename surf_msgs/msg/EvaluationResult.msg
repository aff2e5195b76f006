# One evaluation of the policy: deterministic episodes (action = tanh(mean)) with the task's true reward.
std_msgs/Header header
uint64 step                   # environment steps when evaluated
float64[] returns             # one true return per episode
float64 mean_return
float64 std_return            # population std over the episodes
float64 success_rate          # [%] episodes with success at any step (always 0 on the DMC tasks)
uint32 total_feedback
uint32 labelled_feedback
float64 wall_time             # [s] since the experiment started
