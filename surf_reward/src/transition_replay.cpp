#include "transition_replay.h"
#include "reward_node_params.h"

#include <surf_msgs/node_support.h>
#include <surf_msgs/RunFeedbackRound.h>

#include <filesystem>
#include <fstream>
#include <iomanip>
#include <stdexcept>

#include "reward_learner_bridge.h"
#include "surf/common/check.h"
#include "surf/common/json.h"
#include "surf/loop/run_recorder.h"

namespace surf_reward {

TransitionReplay::TransitionReplay(ros::NodeHandle& nh, ros::NodeHandle& p) {
  output_ = reward_node_param<std::string>(p, "run_folder");
  if (output_.empty())
    throw std::invalid_argument("a replay needs ~run_folder (its output folder; the recorded run's folder stays "
                                "untouched)");
  if (!reward_node_param<std::string>(p, "journal").empty())
    throw std::invalid_argument("a replay runs without a journal (set ~journal to \"\"): it restarts from the bag");
  if (std::filesystem::exists(output_ + "/replay.json"))
    throw std::invalid_argument("the output folder " + output_ + " already holds a replay: choose another one");
  idle_timeout_ = reward_node_param<double>(p, "replay_idle_timeout");
  batch_steps_ = static_cast<size_t>(std::max(1, reward_node_param<int>(p, "replay_batch")));
  const auto topic = reward_node_param<std::string>(p, "replay_transitions_topic");
  // A deep queue: while a round is being answered and trained, the bag keeps playing.
  ros::SubscribeOptions options = ros::SubscribeOptions::create<surf_msgs::Transition>(
      topic, static_cast<uint32_t>(reward_node_param<int>(p, "replay_queue")),
      [this](const surf_msgs::Transition::ConstPtr& m) { on_transition(m); }, ros::VoidPtr(), &queue_);
  sub_ = nh.subscribe(options);
  last_message_ = ros::WallTime::now();
  ROS_INFO("reward_node: replay mode: transitions from %s (play the bag with rosbag play --clock), output in %s",
           topic.c_str(), output_.c_str());
}

TransitionReplay::~TransitionReplay() {
  if (spinner_) spinner_->stop();
}

void TransitionReplay::start(RewardLearnerBridge& bridge) {
  bridge_ = &bridge;
  plan_ = surf::planned_feedback_rounds(bridge.config());
  run_steps_ = bridge.config().steps;
  std::string steps;
  for (const auto& r : plan_) steps += " " + std::to_string(r.step);
  ROS_INFO("reward_node: replaying a %ld-step run; feedback rounds planned at steps%s", static_cast<long>(run_steps_),
           steps.empty() ? " (none)" : steps.c_str());
  {
    std::lock_guard<std::mutex> lock(mutex_);
    last_message_ = ros::WallTime::now();
  }
  spinner_ = std::make_unique<ros::AsyncSpinner>(1, &queue_);
  spinner_->start();
}

void TransitionReplay::on_transition(const surf_msgs::Transition::ConstPtr& msg) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (done_ || failed_) return;
  if (!started_) {
    first_message_ = last_progress_ = ros::WallTime::now();
    if (msg->state.qpos.empty())  // graph:=false runs record none
      ROS_WARN("reward_node: replay: the bag's transitions carry no simulator states: queries can be judged from "
               "true rewards (scripted teachers) but not rendered for a human teacher");
  }
  started_ = true;
  if (msg->step < expected_step_) return;  // a repeated message (another publisher, a latched resend)
  if (msg->step > expected_step_) {
    fail(surf::str("transitions of steps ", expected_step_, "..", msg->step - 1,
                   " never arrived: rosbag play dropped them (play slower with -r, or give it a bigger --queue), "
                   "or the bag lacks them"));
    return;
  }
  if (next_round_ < plan_.size() && msg->step == uint64_t(plan_[next_round_].step)) {
    if (!flush() || !run_round(msg->step)) return;
  }
  batch_.transitions.push_back(*msg);
  episode_return_ += msg->true_reward;
  ++expected_step_;
  if (msg->done) {
    recent_true_returns_.push_back(episode_return_);
    if (recent_true_returns_.size() > 10) recent_true_returns_.pop_front();
    episode_return_ = 0.0;
  }
  if ((msg->done || batch_.transitions.size() >= batch_steps_) && !flush()) return;
  last_message_ = ros::WallTime::now();
  if (int64_t(expected_step_) >= run_steps_) {
    if (next_round_ < plan_.size())
      fail(surf::str("the run's last step is in but ", plan_.size() - next_round_, " planned rounds were not run"));
    else
      finish("complete");
  }
}

bool TransitionReplay::flush() {
  if (batch_.transitions.empty()) return true;
  surf_msgs::AddTransitions::Response res;
  bridge_->add_transitions(batch_, res);
  if (!res.ok) {
    fail("the reward learner refused recorded transitions: " + res.error);
    return false;
  }
  batch_.transitions.clear();
  return true;
}

bool TransitionReplay::run_round(uint64_t step) {
  surf_msgs::RunFeedbackRound::Request req;
  surf_msgs::RunFeedbackRound::Response res;
  req.step = step;
  req.max_queries = static_cast<uint32_t>(plan_[next_round_].max_queries);
  req.recent_true_returns.assign(recent_true_returns_.begin(), recent_true_returns_.end());
  req.wait = true;  // the recorded transitions after this step wait, as the agent does in a synchronous run
  ROS_INFO("reward_node: replay: round %zu at step %lu (%u queries); waiting for the teacher", next_round_,
           static_cast<unsigned long>(step), req.max_queries);
  bridge_->feedback_round(req, res);
  if (!res.ok) {
    fail(surf::str("the feedback round at step ", step, " failed: ", res.error));
    return false;
  }
  rounds_.push_back(res.result);
  ++next_round_;
  last_message_ = ros::WallTime::now();
  return true;
}

bool TransitionReplay::finished() {
  std::unique_lock<std::mutex> lock(mutex_, std::try_to_lock);
  if (!lock) return false;  // a transition or a round is being handled: not idle
  if (done_ || failed_) return true;
  const ros::WallTime now = ros::WallTime::now();
  if (started_ && (now - last_progress_).toSec() >= 10.0) {  // progress with an ETA at the bag's pace so far
    last_progress_ = now;
    const double elapsed = (now - first_message_).toSec();
    const double rate = elapsed > 0 ? expected_step_ / elapsed : 0.0;
    const double eta = rate > 0 ? (run_steps_ - int64_t(expected_step_)) / rate : -1.0;
    ROS_INFO("reward_node: replay: step %lu of %ld (%.1f %%), %zu of %zu rounds, %.0f steps/s, ETA %s",
             static_cast<unsigned long>(expected_step_), static_cast<long>(run_steps_),
             100.0 * expected_step_ / std::max<int64_t>(1, run_steps_), next_round_, plan_.size(), rate,
             eta < 0 ? "?" : surf::format_duration(eta).c_str());
  }
  if (bridge_ && (ros::WallTime::now() - last_message_).toSec() > idle_timeout_) {
    if (!started_) {
      fail(surf::str("no transition arrived in ", idle_timeout_, " s (is rosbag play running, on this topic?)"));
    } else if (flush()) {
      ROS_WARN("reward_node: replay: the bag ended at step %lu of %ld (no transition for %.0f s); %zu of %zu "
               "planned rounds ran",
               static_cast<unsigned long>(expected_step_), static_cast<long>(run_steps_), idle_timeout_, next_round_,
               plan_.size());
      finish("the bag ended early");
    }
  }
  return done_ || failed_;
}

void TransitionReplay::fail(const std::string& why) {
  ROS_ERROR("reward_node: replay failed: %s", why.c_str());
  error_ = why;
  failed_ = true;
  finish("failed");
}

void TransitionReplay::finish(const std::string& how) {
  done_ = true;
  namespace fs = std::filesystem;
  fs::create_directories(output_);
  if (bridge_ && !rounds_.empty() && !failed_) bridge_->save_model_folder(output_);
  std::ofstream out(output_ + "/replay.json");
  out << std::setprecision(10) << "{\n  \"outcome\": " << surf::json_string(how) << ",\n  \"error\": " << surf::json_string(error_)
      << ",\n  \"steps_replayed\": " << expected_step_ << ",\n  \"run_steps\": " << run_steps_
      << ",\n  \"planned_rounds\": " << plan_.size() << ",\n  \"rounds\": [";
  for (size_t i = 0; i < rounds_.size(); ++i) {
    const auto& r = rounds_[i];
    out << (i ? "," : "") << "\n    {\"round\": " << r.feedback_round << ", \"step\": " << r.step
        << ", \"asked\": " << r.asked << ", \"labelled\": " << r.labelled
        << ", \"teacher_agreement\": " << r.teacher_agreement << ", \"train_accuracy\": " << r.train_accuracy
        << ", \"reward_steps\": " << r.reward_steps << ", \"seconds\": " << r.seconds << "}";
  }
  out << "\n  ]\n}\n";
  ROS_INFO("reward_node: replay %s: %lu of %ld steps, %zu of %zu rounds; %s", how.c_str(),
           static_cast<unsigned long>(expected_step_), static_cast<long>(run_steps_), rounds_.size(), plan_.size(),
           rounds_.empty() ? "no model trained" : ("reward model in " + output_ + "/checkpoint/reward.ckpt").c_str());
}

}  // namespace surf_reward
