# What one feedback round did: queries asked and labelled, and the reward model's training on them.
std_msgs/Header header
uint32 feedback_round         # 0-based
uint64 step                   # environment step of the round
uint32 asked                  # queries sent to the teacher this round
uint32 labelled               # labels stored this round (skips excluded)
uint32 total_feedback
uint32 labelled_feedback
uint32 unlabelled_pairs       # SURF: pairs in the unlabelled store
float64 teacher_agreement     # fraction of labels that match the true-return order (scripted teachers)
uint64 reward_steps           # Adam steps of the reward model
uint32 reward_epochs          # PEBBLE: epochs run (early stop at 97 % train accuracy)
float64 train_accuracy
float64 labelled_loss
float64 unlabelled_loss       # SURF: pseudo-label loss (before lambda)
float64 confident_fraction    # SURF: unlabelled pairs with max p >= tau
float64 seconds               # wall time of the round
float64 model_accuracy_before # reward model's preference accuracy against the true reward on 1000 fresh pairs of
float64 model_accuracy_after  #   the learner's recent episodes, before / after this round's update (NaN: none)
float64 query_model_accuracy  # the round's queries with distinct true returns on the labelled window (NaN: none):
float64 query_reward_gap      #   the model's accuracy on them before the update, the mean |true return difference|
float64 query_episode_age     #   per labelled step, their segments' mean age in episodes before the newest
float64 label_distance        # mean distance from the policy's latest states to the nearest labelled state (std units)
