#include "scripted_teacher_bridge.h"
#include "query_round_check.h"

#include <surf_msgs/preference_choice.h>
#include <surf_msgs/node_support.h>
#include <surf_msgs/SubmitLabels.h>
#include <surf_msgs/segment_geometry.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <vector>

#include "surf/loop/experiment_config.h"

namespace surf_teacher {
namespace {

template <typename T>
T required_param(const ros::NodeHandle& nh, const std::string& name) {
  return surf_msgs::required_param<T>(nh, name, "config/scripted_teacher.yaml");
}

TeacherSettings settings_from_params(ros::NodeHandle& nh, ros::NodeHandle& p) {
  TeacherSettings s;
  if (required_param<bool>(p, "from_run_config")) {
    const auto topic = required_param<std::string>(p, "config_topic");
    const double timeout = required_param<double>(p, "config_timeout");
    ROS_INFO("scripted_teacher: waiting for the run's configuration on %s", topic.c_str());
    const surf::ExperimentConfig run = surf::parse_resolved_config_text(
        surf_msgs::wait_for_run_config(nh, topic, timeout, "scripted_teacher"), topic);
    s.preset = run.feedback.teacher;
    s.seed = run.seed;
    s.double_multiplication = run.feedback.teacher_threshold_quirk;
    return s;
  }
  s.preset = required_param<std::string>(p, "preset");
  s.seed = static_cast<uint64_t>(required_param<int>(p, "seed"));
  s.double_multiplication = required_param<bool>(p, "threshold_double_multiplication");
  return s;
}

surf::teacher::TeacherConfig config_from(const TeacherSettings& s, ros::NodeHandle& p) {
  auto config = surf::teacher::teacher_preset(s.preset);
  config.threshold_double_multiplication = s.double_multiplication;
  config.skip_recomputes_whole_segment = required_param<bool>(p, "skip_recomputes_whole_segment");
  return config;
}

}  // namespace

ScriptedTeacherBridge::ScriptedTeacherBridge(ros::NodeHandle& nh, ros::NodeHandle& p)
    : ScriptedTeacherBridge(nh, p, settings_from_params(nh, p)) {}

ScriptedTeacherBridge::ScriptedTeacherBridge(ros::NodeHandle& nh, ros::NodeHandle& p, const TeacherSettings& s)
    : teacher_(config_from(s, p)), teacher_id_(required_param<std::string>(p, "teacher_id")), seed_(s.seed) {
  surf_msgs::log_effective_params(p, "scripted_teacher");
  if (teacher_id_.empty()) teacher_id_ = s.preset;
  const auto topic = required_param<std::string>(p, "queries_topic");
  const auto service = required_param<std::string>(p, "submit_service");
  const double resend = required_param<double>(p, "resend_period");
  if (!(resend > 0)) throw std::invalid_argument("~resend_period must be > 0");
  fault_after_ = required_param<int>(p, "fault_exit_after_labels");
  fault_marker_ = required_param<std::string>(p, "fault_marker");
  answer_delay_ = required_param<double>(p, "answer_delay");
  ROS_INFO("scripted_teacher: preset %s, seed %lu, threshold quirk %d, id %s, queries %s, labels -> %s, resend every "
           "%.2f s", s.preset.c_str(), static_cast<unsigned long>(s.seed), int(s.double_multiplication),
           teacher_id_.c_str(), topic.c_str(), service.c_str(), resend);
  submit_ = nh.serviceClient<surf_msgs::SubmitLabels>(service);
  queries_sub_ = nh.subscribe(topic, 10, &ScriptedTeacherBridge::on_round, this);
  resend_timer_ = nh.createTimer(ros::Duration(resend), [this](const ros::TimerEvent&) { deliver(); });
}

void ScriptedTeacherBridge::on_round(const surf_msgs::QueryRound::ConstPtr& round) {
  // Checked before it counts as seen: a malformed round must not hide the real one of that number.
  if (const std::string why = scripted_round_error(*round); !why.empty()) {
    ROS_WARN("scripted_teacher: round %u ignored: %s", round->feedback_round, why.c_str());
    return;
  }
  if (!rounds_seen_.insert(round->feedback_round).second) return;  // a latched round seen again
  const size_t n = round->queries.size();
  const auto& q0 = round->queries.front();
  const int steps = static_cast<int>(q0.first.steps);
  surf::teacher::RewardMatrix r0(n, steps), r1(n, steps);
  for (size_t i = 0; i < n; ++i) {
    const auto& q = round->queries[i];
    if (q.first.true_reward.size() != static_cast<size_t>(steps) ||
        q.second.true_reward.size() != static_cast<size_t>(steps)) {
      ROS_WARN("scripted_teacher: round %u query %lu has no true rewards of %d steps; round ignored",
               round->feedback_round, static_cast<unsigned long>(q.query_id), steps);
      return;
    }
    for (int t = 0; t < steps; ++t) {
      r0(i, t) = q.first.true_reward[t];
      r1(i, t) = q.second.true_reward[t];
    }
  }
  // The round's segment geometry (judged window, margins) also sets the thresholds' margin, as in process.
  auto config = teacher_.config();
  config.segment = surf_msgs::segment_geometry(q0);
  config.episode_length = static_cast<int>(round->episode_length);
  if (config.segment.stored_steps() != steps) {
    ROS_WARN("scripted_teacher: round %u: segments of %d steps do not match their judged window %d+%d; round ignored",
             round->feedback_round, steps, config.segment.label_start(), config.segment.label_steps);
    return;
  }
  surf::teacher::ScriptedTeacher teacher(config);
  teacher.update_thresholds(round->recent_true_returns, round->first_round);
  const ros::Time shown = ros::Time::now();
  surf::Rng rng(surf::teacher::teacher_round_seed(seed_, static_cast<int>(round->feedback_round)));
  const auto preferences = teacher.label(r0, r1, rng);
  for (size_t i = 0; i < n; ++i) {
    surf_msgs::PreferenceLabel label;
    label.header.stamp = ros::Time::now();
    label.query_id = round->queries[i].query_id;
    label.feedback_round = round->feedback_round;
    label.choice = surf_msgs::to_choice(preferences[i]);
    label.teacher_kind = surf_msgs::PreferenceLabel::TEACHER_SCRIPTED;
    label.teacher_id = teacher_id_;
    label.shown_stamp = shown;
    label.answered_stamp = label.header.stamp;
    unacknowledged_[label.query_id] = label;
  }
  ROS_INFO("scripted_teacher: round %u: %zu labels", round->feedback_round, n);
  hold_until_ = ros::WallTime::now() + ros::WallDuration(answer_delay_);
  deliver();
}

void ScriptedTeacherBridge::deliver() {
  if (unacknowledged_.empty() || ros::WallTime::now() < hold_until_) return;
  surf_msgs::SubmitLabels srv;
  for (const auto& [id, label] : unacknowledged_) srv.request.labels.push_back(label);
  // Fault injection for the restart test: deliver part of a round, then die as if killed (once per marker file).
  const bool crash = fault_after_ > 0 && !std::filesystem::exists(fault_marker_);
  if (crash && srv.request.labels.size() > size_t(fault_after_)) srv.request.labels.resize(fault_after_);
  if (!submit_.call(srv)) {
    ROS_WARN_THROTTLE(5.0, "scripted_teacher: %zu labels not delivered yet (learner not reachable); will resend",
                      unacknowledged_.size());
    return;
  }
  for (uint64_t id : srv.response.accepted_query_ids) unacknowledged_.erase(id);
  if (crash) {
    std::ofstream(fault_marker_) << "scripted_teacher crashed on purpose after " << fault_after_ << " labels\n";
    ROS_ERROR("scripted_teacher: fault injection: exiting after %d acknowledged labels", fault_after_);
    std::_Exit(3);
  }
  for (size_t i = 0; i < srv.response.refused_query_ids.size(); ++i) {
    const uint64_t id = srv.response.refused_query_ids[i];
    ROS_WARN("scripted_teacher: label for query %lu refused: %s", static_cast<unsigned long>(id),
             i < srv.response.refused_reasons.size() ? srv.response.refused_reasons[i].c_str() : "?");
    unacknowledged_.erase(id);  // a refusal is final (closed round, unknown id): resending would not help
  }
}

}  // namespace surf_teacher
