#include "surf_reward/coverage_model_conversion.h"

namespace surf_reward {

surf_msgs::CoverageModel to_coverage_msg(const surf::CoverageSnapshot& s) {
  surf_msgs::CoverageModel m;
  m.model_version = s.model_version;
  m.feedback_round = s.feedback_round;
  m.step = s.step;
  m.task = s.task;
  m.obs_dim = s.obs_dim;
  m.action_dim = s.action_dim;
  m.iterations = s.iterations;
  m.reward_model_checksum = s.reward_model_checksum;
  m.format = s.format;
  m.checksum = s.checksum;
  m.data.assign(s.payload.begin(), s.payload.end());
  return m;
}

surf::CoverageSnapshot from_coverage_msg(const surf_msgs::CoverageModel& m) {
  surf::CoverageSnapshot s;
  s.model_version = m.model_version;
  s.feedback_round = m.feedback_round;
  s.step = m.step;
  s.task = m.task;
  s.obs_dim = m.obs_dim;
  s.action_dim = m.action_dim;
  s.iterations = m.iterations;
  s.reward_model_checksum = m.reward_model_checksum;
  s.format = m.format;
  s.checksum = m.checksum;
  s.payload.assign(m.data.begin(), m.data.end());
  return s;
}

}  // namespace surf_reward
