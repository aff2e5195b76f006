#include "body_frames.h"

#include <cmath>
#include <stdexcept>

namespace surf_sim {

BodyFrames::BodyFrames(double rate_hz, const std::string& parent_frame, const std::string& child_prefix)
    : parent_frame_(parent_frame), child_prefix_(child_prefix) {
  if (!std::isfinite(rate_hz) || rate_hz < 0.0)
    throw std::invalid_argument("tf_rate must be a finite number >= 0 (0 disables the body frames)");
  if (parent_frame_.empty()) throw std::invalid_argument("tf_parent_frame must not be empty");
  if (rate_hz == 0.0) return;
  period_ = 1.0 / rate_hz;
  broadcaster_ = std::make_unique<tf2_ros::TransformBroadcaster>();
}

std::vector<geometry_msgs::TransformStamped> BodyFrames::transforms(const std::vector<surf::BodyPose>& poses,
                                                                    double sim_time) const {
  std::vector<geometry_msgs::TransformStamped> out(poses.size());
  const ros::Time stamp(sim_time);
  for (size_t i = 0; i < poses.size(); ++i) {
    const surf::BodyPose& p = poses[i];
    geometry_msgs::TransformStamped& t = out[i];
    t.header.stamp = stamp;
    t.header.frame_id = parent_frame_;
    t.child_frame_id = child_prefix_ + p.name;
    t.transform.translation.x = p.position[0];
    t.transform.translation.y = p.position[1];
    t.transform.translation.z = p.position[2];
    // BodyPose is (w, x, y, z) like MuJoCo; ROS messages name the parts.
    t.transform.rotation.w = p.orientation[0];
    t.transform.rotation.x = p.orientation[1];
    t.transform.rotation.y = p.orientation[2];
    t.transform.rotation.z = p.orientation[3];
  }
  return out;
}

bool BodyFrames::update(const surf::Task& task, double sim_time) {
  if (!enabled() || sim_time <= 0.0 || (sent_any_ && sim_time <= last_sent_)) return false;
  constexpr double kSlack = 1e-9;  // simulated time is a sum of control steps: allow its rounding
  if (sent_any_ && !episode_started_ && sim_time < next_due_ - kSlack) return false;
  const std::vector<surf::BodyPose> poses = task.body_poses();
  for (const auto& p : poses) {
    for (double v : p.position)
      if (!std::isfinite(v)) return false;
    for (double v : p.orientation)
      if (!std::isfinite(v)) return false;
  }
  broadcaster_->sendTransform(transforms(poses, sim_time));
  // The schedule keeps the average rate even when the control step does not divide the period.
  next_due_ = sent_any_ && !episode_started_ ? next_due_ + period_ : sim_time + period_;
  if (next_due_ <= sim_time + kSlack) next_due_ = sim_time + period_;
  sent_any_ = true;
  episode_started_ = false;
  last_sent_ = sim_time;
  return true;
}

}  // namespace surf_sim
