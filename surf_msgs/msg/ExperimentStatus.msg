# Progress of a running experiment, published about once a second by the experiment driver.
std_msgs/Header header
string task
string method                 # sac | pebble | surf
uint64 seed
uint64 step                   # environment steps done
uint64 total_steps
string phase                  # seed | pretrain | train
float64 steps_per_second      # average since the start
float64 elapsed               # [s] wall time since the start
float64 eta                   # [s] estimated wall time left (-1 when unknown)
uint32 total_feedback         # queries asked so far
uint32 labelled_feedback      # labels received so far
uint32 budget                 # queries allowed over the run
float64 last_eval_mean_return # NaN before the first evaluation
bool finished
