# All queries of one feedback round, published (latched) by the reward learner for whichever teacher is running.
# A teacher answers each query once through the SubmitLabels service and resends until it is acknowledged.
std_msgs/Header header
uint32 feedback_round         # 0-based
bool first_round              # scripted teachers: thresholds use margin*eps at the first round (B-Pref)
float64[] recent_true_returns # scripted teachers: true returns of the last episodes (thresholds); empty for humans
uint32 episode_length         # steps per episode in the segments' steps: control steps, agent steps in a pixel run
                              # (thresholds: margin = mean(recent) * segment / episode_length)
uint32 budget_left            # queries that may still be asked after this round
SegmentPairQuery[] queries
