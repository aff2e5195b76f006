#include "remote_coverage.h"

#include <stdexcept>

#include "surf/common/check.h"
#include "surf/loop/feedback_plan.h"
#include "surf/loop/ppe_coverage.h"
#include "surf_reward/coverage_model_conversion.h"

namespace surf_agent {
namespace {

uint64_t checksum_of(const std::vector<uint8_t>& bytes) {
  return surf::reward_model_checksum(std::string(bytes.begin(), bytes.end()));
}

}  // namespace

RemoteCoverage::RemoteCoverage(ros::NodeHandle& nh, const std::string& topic, const surf::ExperimentConfig& config,
                               int obs_dim, int action_dim)
    : topic_(topic),
      inbox_(surf::morse_config(config, obs_dim, action_dim), config.task,
             static_cast<uint32_t>(surf::FeedbackSchedule(config).rounds().size())) {
  ros::NodeHandle queued(nh);
  queued.setCallbackQueue(&queue_);
  // Deep enough for every round's network of a run plus stray messages: none is lost before its model comes.
  sub_ = queued.subscribe<surf_msgs::CoverageModel>(topic_, 100, [this](const surf_msgs::CoverageModel::ConstPtr& m) {
    const std::string why = inbox_.receive(surf_reward::from_coverage_msg(*m));
    if (!why.empty()) refuse(why);
  });
}

void RemoteCoverage::refuse(const std::string& why) {
  ++refused_;
  ROS_WARN("agent: refused a CoverageModel on %s: %s", topic_.c_str(), why.c_str());
}

bool RemoteCoverage::try_install(uint32_t version, uint64_t reward_checksum) {
  queue_.callAvailable();  // what has arrived, without waiting
  std::string why;
  const bool installed = inbox_.install(version, reward_checksum, &why);
  if (!why.empty()) refuse(why);
  return installed;
}

bool RemoteCoverage::try_install(uint32_t version, const std::vector<uint8_t>& reward_model) {
  return try_install(version, checksum_of(reward_model));
}

void RemoteCoverage::install(uint32_t version, const std::vector<uint8_t>& reward_model, double timeout) {
  const uint64_t checksum = checksum_of(reward_model);
  const ros::WallTime start = ros::WallTime::now();
  while (!try_install(version, checksum)) {
    if (!ros::ok()) throw std::runtime_error(surf::str("shutting down while waiting for coverage model ", version));
    if (timeout > 0 && (ros::WallTime::now() - start).toSec() > timeout)
      throw std::runtime_error(surf::str("no valid CoverageModel for reward model version ", version, " on ", topic_,
                                         " after ", timeout, " s (", refused_, " refused so far; does reward_node "
                                         "publish it on that topic?)"));
    if ((ros::WallTime::now() - start).toSec() > 1.0)  // it usually follows the round's answer within ms
      ROS_INFO_THROTTLE(10.0, "agent: waiting for the Morse network of reward model version %u on %s", version,
                        topic_.c_str());
    queue_.callAvailable(ros::WallDuration(0.05));
  }
  ROS_INFO("agent: Morse network of reward model version %u installed (%ld Adam steps)", version,
           static_cast<long>(current().iterations_trained()));
}

}  // namespace surf_agent
