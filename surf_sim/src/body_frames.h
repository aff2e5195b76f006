// The tf2 frames of the simulated bodies: world poses from the core task, stamped with the simulated time,
// sent at a fixed rate of simulated time from the lock-step calls (no wall-clock timer).
#pragma once

#include <geometry_msgs/TransformStamped.h>
#include <tf2_ros/transform_broadcaster.h>

#include <memory>
#include <string>
#include <vector>

#include "surf/tasks/task.h"

namespace surf_sim {

class BodyFrames {
 public:
  // rate_hz: frames per second of simulated time, 0 disables (nothing is advertised). Child frames are
  // `child_prefix` + body name, all relative to `parent_frame`. Throws std::invalid_argument for a negative
  // or non-finite rate or an empty parent frame.
  BodyFrames(double rate_hz, const std::string& parent_frame, const std::string& child_prefix);

  // A new episode began: its first pose is sent at the next chance, whatever the rate says.
  void episode_started() { episode_started_ = true; }
  // Sends the poses of `task` stamped `sim_time` if they are due. Nothing is sent at time 0 (ROS's "unset"
  // time), twice with one stamp (tf2 drops repeated stamps), or when a pose is not finite (a diverged
  // simulation). Returns whether it sent.
  bool update(const surf::Task& task, double sim_time);

  bool enabled() const { return broadcaster_ != nullptr; }

  // The transforms for `poses` at `sim_time` (exposed for tests and tools).
  std::vector<geometry_msgs::TransformStamped> transforms(const std::vector<surf::BodyPose>& poses,
                                                          double sim_time) const;

 private:
  double period_ = 0.0;  // simulated seconds between sends
  std::string parent_frame_, child_prefix_;
  std::unique_ptr<tf2_ros::TransformBroadcaster> broadcaster_;
  bool sent_any_ = false, episode_started_ = false;
  double last_sent_ = 0.0, next_due_ = 0.0;
};

}  // namespace surf_sim
