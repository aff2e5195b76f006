#include "learner_progress_publisher.h"

#include <surf_msgs/RewardLearnerProgress.h>

#include "surf_reward/message_conversion.h"

namespace surf_reward {

LearnerProgressPublisher::LearnerProgressPublisher(ros::NodeHandle& nh, const std::string& topic, double period,
                                                   int rounds_planned)
    : pub_(nh.advertise<surf_msgs::RewardLearnerProgress>(topic, 10)),
      period_(period),
      rounds_planned_(rounds_planned) {}

void LearnerProgressPublisher::publish(const surf::LearnerProgress& p, bool force) {
  const ros::WallTime now = ros::WallTime::now();
  const bool new_stage = p.round != last_round_ || p.stage != last_stage_;
  if (!force && !new_stage && (now - last_).toSec() < period_) return;
  last_ = now;
  last_round_ = p.round;
  last_stage_ = p.stage;
  surf_msgs::RewardLearnerProgress m = to_progress_msg(p, rounds_planned_);
  m.header.stamp = ros::Time::now();
  pub_.publish(m);
}

}  // namespace surf_reward
