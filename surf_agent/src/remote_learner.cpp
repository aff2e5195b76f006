#include "remote_learner.h"

#include <ros/topic.h>
#include <surf_msgs/AddTransitions.h>
#include <surf_msgs/RunFeedbackRound.h>

#include <algorithm>
#include <stdexcept>

#include "surf/common/check.h"
#include "surf/loop/ensemble_reward.h"
#include "surf/nn/serialize.h"
#include "surf/loop/preference_learner.h"
#include "surf_reward/message_conversion.h"

namespace surf_agent {

RemoteLearner::RemoteLearner(ros::NodeHandle& nh, const surf::ExperimentConfig& config, const surf::TaskSpec& spec,
                             RemoteLearnerOptions options)
    : nh_(nh), config_(config), options_(std::move(options)), obs_dim_(spec.obs_dim), action_dim_(spec.action_dim) {
  const ros::Duration wait = options_.timeout > 0 ? ros::Duration(options_.timeout) : ros::Duration(-1);
  for (const auto& name : {options_.transitions_service, options_.feedback_service})
    if (!ros::service::waitForService(name, wait))
      throw std::runtime_error(surf::str("reward learner service ", name, " not available after ", options_.timeout,
                                         " s (is reward_node running?)"));
  const auto initial = ros::topic::waitForMessage<surf_msgs::RewardModel>(
      options_.model_topic, nh_, options_.timeout > 0 ? ros::Duration(options_.timeout) : ros::Duration());
  if (!initial) throw std::runtime_error("no reward model on " + options_.model_topic);
  surf::Rng unused(0);  // the weights come from the learner's model
  ensemble_ = std::make_unique<surf::reward::RewardEnsemble>(
      surf::reward_ensemble_config(config_, obs_dim_, action_dim_), unused);
  // Subscribed before the first round, so that no round's network is missed.
  if (config_.ppe.ext)
    coverage_ = std::make_unique<RemoteCoverage>(nh_, options_.coverage_topic, config_, obs_dim_, action_dim_);
  load(*initial);
  if (initial->version != 0 && !options_.resuming)
    throw std::runtime_error(surf::str("reward node already at model version ", initial->version,
                                       ": it belongs to a run in progress (restart it for a new run)"));
  ros::NodeHandle progress_nh(nh_);
  progress_nh.setCallbackQueue(&progress_queue_);
  progress_sub_ = progress_nh.subscribe<surf_msgs::RewardLearnerProgress>(
      options_.progress_topic, 10,
      [this](const surf_msgs::RewardLearnerProgress::ConstPtr& m) { report(surf_reward::from_progress_msg(*m)); });
  progress_spinner_ = std::make_unique<ros::AsyncSpinner>(1, &progress_queue_);
  progress_spinner_->start();
  if (options_.asynchronous) {
    model_sub_ = nh_.subscribe<surf_msgs::RewardModel>(options_.model_topic, 2,
                                                       [this](const surf_msgs::RewardModel::ConstPtr& m) { latest_ = m; });
    status_sub_ = nh_.subscribe<surf_msgs::RewardLearnerStatus>(
        options_.status_topic, 10, [this](const surf_msgs::RewardLearnerStatus::ConstPtr& m) {
          labelled_feedback_ = static_cast<int>(m->labelled_feedback);
          status_ = m;
        });
  }
}

bool RemoteLearner::take_new_model() {
  if (!latest_ || latest_->version <= model_version_) return false;
  // EXT: the model waits for its Morse network (another topic: it may arrive a little later).
  if (coverage_ && !coverage_->try_install(latest_->version, latest_->data)) return false;
  load(*latest_);
  ROS_INFO("agent: reward model version %u installed (asynchronous); relabelling", model_version_);
  return true;
}

bool RemoteLearner::wait_for_open_rounds(double timeout) {
  if (!options_.asynchronous) return true;
  // Model version v is the one trained by round v - 1: all rounds are done at version rounds_. The learner's
  // status at that version brings the final labelled count (it is published every status_period).
  const ros::WallTime start = ros::WallTime::now();
  ros::WallTime last_log;
  auto done = [this] {
    return latest_ && latest_->version >= uint32_t(rounds_) && status_ && status_->model_version >= uint32_t(rounds_);
  };
  while (ros::ok() && !done()) {
    if (timeout > 0 && (ros::WallTime::now() - start).toSec() > timeout) return false;
    if ((ros::WallTime::now() - last_log).toSec() >= 10.0) {
      last_log = ros::WallTime::now();
      ROS_INFO("agent: steps done; waiting for the asynchronous feedback round(s): model version %u of %d, %u "
               "queries of the open round unanswered", latest_ ? latest_->version : 0u, rounds_,
               status_ ? status_->pending_queries : 0u);
    }
    ros::spinOnce();
    ros::WallDuration(0.05).sleep();
  }
  if (!take_new_model() && coverage_ && latest_ && latest_->version > model_version_) {
    coverage_->install(latest_->version, latest_->data, options_.timeout);
    take_new_model();
  }
  return done();
}

void RemoteLearner::load(const surf_msgs::RewardModel& model) {
  surf_reward::load_model_msg(model, config_.task, *ensemble_);
  model_version_ = model.version;
}

template <typename Service>
void RemoteLearner::call_until_answered(const std::string& name, Service& srv) const {
  // Both services are idempotent (a resend is recognised by its steps), so a lost answer is simply retried.
  const ros::WallTime start = ros::WallTime::now();
  while (!ros::service::call(name, srv)) {
    if (!ros::ok()) throw std::runtime_error("shutting down during " + name);
    if (options_.timeout > 0 && (ros::WallTime::now() - start).toSec() > options_.timeout)
      throw std::runtime_error(surf::str(name, " unreachable for ", options_.timeout, " s (reward_node gone?)"));
    ROS_WARN_THROTTLE(5.0, "agent: %s did not answer; retrying", name.c_str());
    ros::WallDuration(0.2).sleep();
  }
}

void RemoteLearner::queue(const surf_msgs::Transition& transition) {
  batch_.push_back(transition);
  if (transition.done || batch_.size() >= options_.batch_steps) flush();
}

void RemoteLearner::flush() const {
  if (batch_.empty()) return;
  surf_msgs::AddTransitions srv;
  srv.request.transitions = batch_;
  call_until_answered(options_.transitions_service, srv);
  if (!srv.response.ok) throw std::runtime_error("reward node refused transitions: " + srv.response.error);
  sent_steps_ = batch_.back().step + 1;
  if (srv.response.next_step != std::max(sent_steps_, held_at_resume_))
    throw std::runtime_error(surf::str("reward node holds ", srv.response.next_step, " steps, the agent sent ",
                                       sent_steps_));
  batch_.clear();
}

surf::FeedbackRoundStats RemoteLearner::feedback_round(int max_queries, const std::deque<double>& recent_true_returns) {
  flush();
  surf_msgs::RunFeedbackRound srv;
  srv.request.step = sent_steps_;
  srv.request.max_queries = static_cast<uint32_t>(max_queries);
  srv.request.recent_true_returns.assign(recent_true_returns.begin(), recent_true_returns.end());
  srv.request.wait = !options_.asynchronous || rounds_ == 0;
  call_until_answered(options_.feedback_service, srv);
  if (!srv.response.ok) throw std::runtime_error("reward node: feedback round failed: " + srv.response.error);
  if (!srv.request.wait) {  // asked; the model comes later on the topic
    surf::FeedbackRoundStats s;
    s.round = rounds_++;
    s.asked = static_cast<int>(srv.response.result.asked);
    total_feedback_ += s.asked;
    s.total_feedback = total_feedback_;
    s.labelled_feedback = labelled_feedback_;
    return s;
  }
  load(srv.response.model);
  if (coverage_) coverage_->install(model_version_, srv.response.model.data, options_.timeout);
  const surf::FeedbackRoundStats s = surf_reward::from_result_msg(srv.response.result);
  rounds_ = s.round + 1;
  total_feedback_ = s.total_feedback;
  labelled_feedback_ = s.labelled_feedback;
  return s;
}

void RemoteLearner::save(const std::string& prefix) const {
  flush();
  ensemble_->save(prefix + "reward.ckpt");
  if (coverage_) coverage_->save(prefix + "coverage.ckpt");
  surf::nn::BinaryWriter out;
  out.u64("sent_steps", sent_steps_);
  out.u32("rounds", static_cast<uint32_t>(rounds_));
  out.u32("total_feedback", static_cast<uint32_t>(total_feedback_));
  out.u32("labelled_feedback", static_cast<uint32_t>(labelled_feedback_));
  out.u32("model_version", model_version_);
  out.save(prefix + "remote_learner.ckpt", "remote_learner", 1);
}

void RemoteLearner::load(const std::string& prefix) {
  if (options_.asynchronous)
    throw std::runtime_error("resuming a graph run with feedback:=async is not supported (rounds may be in flight "
                             "in reward_node); resume it with feedback:=sync or start a new run");
  surf::nn::BinaryReader in(prefix + "remote_learner.ckpt", "remote_learner", 1);
  sent_steps_ = in.u64("sent_steps");
  rounds_ = static_cast<int>(in.u32("rounds"));
  total_feedback_ = static_cast<int>(in.u32("total_feedback"));
  labelled_feedback_ = static_cast<int>(in.u32("labelled_feedback"));
  model_version_ = in.u32("model_version");
  in.expect_end();
  ensemble_->load(prefix + "reward.ckpt");
  if (coverage_) {
    coverage_->load(prefix + "coverage.ckpt");
    if (coverage_->installed_version() != model_version_)
      throw std::runtime_error(surf::str("cannot resume: coverage.ckpt holds the Morse network of reward model ",
                                         coverage_->installed_version(), ", the checkpoint's model is version ",
                                         model_version_));
  }
  batch_.clear();
  // The reward node must hold at least what this checkpoint sent (the resend skips the rest).
  surf_msgs::AddTransitions probe;  // an empty batch: answers the learner's next step, stores nothing
  call_until_answered(options_.transitions_service, probe);
  if (!probe.response.ok || probe.response.next_step < sent_steps_)
    throw std::runtime_error(surf::str("cannot resume: reward_node holds ", probe.response.next_step,
                                       " steps but the agent's checkpoint sent ", sent_steps_,
                                       probe.response.ok ? " (its journal is behind: was it deleted?)"
                                                         : ": " + probe.response.error));
  held_at_resume_ = probe.response.next_step;
  ROS_INFO("agent: resuming with reward model version %u (round %d, %d queries asked); reward_node holds %lu steps",
           model_version_, rounds_, total_feedback_, static_cast<unsigned long>(probe.response.next_step));
}

float RemoteLearner::predict(const Eigen::VectorXf& obs, const Eigen::VectorXf& action) {
  return surf::ensemble_reward(*ensemble_, obs, action, step_features_);
}

float RemoteLearner::predict_with_bonus(const Eigen::VectorXf& obs, const Eigen::VectorXf& action, float& bonus) {
  return surf::ensemble_reward(*ensemble_, obs, action, step_features_, &bonus);
}

void RemoteLearner::relabel(surf::rl::ReplayBuffer& buffer) { surf::relabel_with_ensemble(*ensemble_, buffer); }

}  // namespace surf_agent
