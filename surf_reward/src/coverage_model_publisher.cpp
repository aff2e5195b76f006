#include "coverage_model_publisher.h"

#include "surf_reward/coverage_model_conversion.h"

namespace surf_reward {

CoverageModelPublisher::CoverageModelPublisher(ros::NodeHandle& nh, const std::string& topic)
    : pub_(nh.advertise<surf_msgs::CoverageModel>(topic, 1, /*latch=*/true)) {}

void CoverageModelPublisher::publish(const surf::reward::MorseNetwork& net, const surf_msgs::RewardModel& model) {
  if (!pub_ || model.version == 0) return;
  const std::string reward_bytes(model.data.begin(), model.data.end());
  surf_msgs::CoverageModel m =
      to_coverage_msg(surf::make_coverage_snapshot(net, model.version, model.step, model.task, reward_bytes));
  m.header.stamp = model.header.stamp;
  pub_.publish(m);
}

}  // namespace surf_reward
