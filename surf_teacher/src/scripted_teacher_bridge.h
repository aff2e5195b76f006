// Translates QueryRound messages into surf_core ScriptedTeacher calls and delivers the labels through the
// SubmitLabels service, resending until every label is acknowledged. No teaching logic here.
#pragma once

#include <ros/ros.h>
#include <surf_msgs/PreferenceLabel.h>
#include <surf_msgs/QueryRound.h>

#include <map>
#include <set>
#include <string>

#include "surf/common/rng.h"
#include "surf/teacher/scripted_teacher.h"

namespace surf_teacher {

// Preset, seed and threshold quirk: the run's (from /surf/config) or the yaml's.
struct TeacherSettings {
  std::string preset;
  uint64_t seed = 0;
  bool double_multiplication = true;
};

class ScriptedTeacherBridge {
 public:
  // With ~from_run_config, waits for the run's configuration (preset, seed, quirk); else the yaml's values.
  ScriptedTeacherBridge(ros::NodeHandle& nh, ros::NodeHandle& private_nh);

  // Labels every query of a round not seen before and queues the labels for delivery.
  void on_round(const surf_msgs::QueryRound::ConstPtr& round);
  // Sends the labels not yet acknowledged (called from a timer).
  void deliver();

  size_t pending() const { return unacknowledged_.size(); }

 private:
  ScriptedTeacherBridge(ros::NodeHandle& nh, ros::NodeHandle& private_nh, const TeacherSettings& settings);

  surf::teacher::ScriptedTeacher teacher_;
  std::string teacher_id_;
  uint64_t seed_;  // the run seed: round r draws from teacher_round_seed(seed_, r), as in process
  std::set<uint32_t> rounds_seen_;
  std::map<uint64_t, surf_msgs::PreferenceLabel> unacknowledged_;  // by query id
  ros::Subscriber queries_sub_;
  ros::ServiceClient submit_;
  ros::Timer resend_timer_;
  int fault_after_ = 0;       // tests: > 0 exits after that many labels are acknowledged (once)
  double answer_delay_ = 0.0;  // tests: [s] a round waits this long before its labels are delivered
  ros::WallTime hold_until_;
  std::string fault_marker_;
};

}  // namespace surf_teacher
