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

class ScriptedTeacherBridge {
 public:
  ScriptedTeacherBridge(ros::NodeHandle& nh, ros::NodeHandle& private_nh);

  // Labels every query of a round not seen before and queues the labels for delivery.
  void on_round(const surf_msgs::QueryRound::ConstPtr& round);
  // Sends the labels not yet acknowledged (called from a timer).
  void deliver();

  size_t pending() const { return unacknowledged_.size(); }

 private:
  surf::teacher::ScriptedTeacher teacher_;
  std::string teacher_id_;
  surf::Rng rng_;
  std::set<uint32_t> rounds_seen_;
  std::map<uint64_t, surf_msgs::PreferenceLabel> unacknowledged_;  // by query id
  ros::Subscriber queries_sub_;
  ros::ServiceClient submit_;
  ros::Timer resend_timer_;
};

}  // namespace surf_teacher
