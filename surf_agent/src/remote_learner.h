// The reward learner of a PEBBLE / SURF run as seen from the agent when it runs in reward_node: transitions go
// out in acknowledged batches, a feedback round is one synchronous service call that returns the trained model,
// and r_hat / relabelling use a local copy of that model (the same weights, so the same numbers as in process).
#pragma once

#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <surf_msgs/RewardLearnerStatus.h>
#include <surf_msgs/RewardModel.h>
#include <surf_msgs/Transition.h>

#include <memory>
#include <string>
#include <vector>

#include "remote_coverage.h"
#include "surf/loop/experiment_config.h"
#include "surf/loop/reward_learning.h"
#include "surf/reward/reward_ensemble.h"
#include "surf/tasks/task.h"

namespace surf_agent {

// Every field comes from surf_agent/config/agent_node.yaml (the single source of the node's defaults).
struct RemoteLearnerOptions {
  std::string transitions_service;  // reward_node's AddTransitions
  std::string feedback_service;     // reward_node's RunFeedbackRound
  std::string model_topic;          // reward_node's latched RewardModel
  std::string coverage_topic;       // reward_node's latched CoverageModel (ppe.ext only)
  double timeout = 0.0;     // [s] to wait for the learner at start and after a lost connection (0: forever)
  size_t batch_steps = 0;   // transitions per AddTransitions call (and at every episode end)
  // After the first round (always synchronous: PEBBLE's critic reset needs its model), ask for rounds without
  // waiting; each model is installed when it arrives and the loop relabels then.
  bool asynchronous = false;
  std::string status_topic;    // RewardLearnerStatus
  std::string progress_topic;  // RewardLearnerProgress, forwarded to the progress sink
  // The agent resumes a run (load() follows): the learner may be past model version 0.
  bool resuming = false;
};

class RemoteLearner : public surf::RewardLearning {
 public:
  // Waits for the learner's services and its initial model (version 0, latched).
  RemoteLearner(ros::NodeHandle& nh, const surf::ExperimentConfig& config, const surf::TaskSpec& spec,
                RemoteLearnerOptions options);

  // Transitions reach the learner through queue() (the agent's transition stream, with simulator states).
  void add_step(const Eigen::VectorXf&, const Eigen::VectorXf&, float, bool) override {}
  void queue(const surf_msgs::Transition& transition);

  surf::FeedbackRoundStats feedback_round(int max_queries, const std::deque<double>& recent_true_returns) override;
  float predict(const Eigen::VectorXf& obs, const Eigen::VectorXf& action) override;
  // RUNE: the local copy of the model has every member, so the bonus is computed here as in process.
  float predict_with_bonus(const Eigen::VectorXf& obs, const Eigen::VectorXf& action, float& bonus) override;
  void relabel(surf::rl::ReplayBuffer& buffer) override;
  bool take_new_model() override;
  // ppe.ext: the Morse network installed with the reward model of the same version (untrained before).
  const surf::reward::MorseNetwork* coverage_model() const override {
    return coverage_ ? &coverage_->current() : nullptr;
  }
  int rounds() const override { return rounds_; }
  int total_feedback() const override { return total_feedback_; }
  int labelled_feedback() const override { return labelled_feedback_; }
  // The model the agent uses (prefix + "reward.ckpt", with ppe.ext its Morse network "coverage.ckpt") and this
  // side's counters (prefix + "remote_learner.ckpt"),
  // after sending every queued transition: a checkpoint never holds steps the learner lacks, so a resumed agent's
  // resend always joins on. The reward node saves the learner's own state into <run>/reward_node/ (and can
  // rebuild it from its journal).
  void save(const std::string& prefix) const override;
  // Resuming: the model and counters of save(). The reward node may be one round ahead (a round that finished
  // after this checkpoint): the agent asks it again at the same step and gets the same answer (the resend rule of
  // RunFeedbackRound).
  void load(const std::string& prefix) override;

  uint32_t model_version() const { return model_version_; }
  // Asynchronous schedule, at the end of the run: waits until every asked round is answered and trained (its
  // model installed), logging what is pending every 10 s; `timeout` [s] (0: forever). False on timeout.
  bool wait_for_open_rounds(double timeout);

 private:
  void flush() const;
  void load(const surf_msgs::RewardModel& model);
  template <typename Service>
  void call_until_answered(const std::string& name, Service& srv) const;

  ros::NodeHandle nh_;
  ros::Subscriber model_sub_, status_sub_;
  // Progress arrives while feedback_round() blocks in its service call: its own queue and thread.
  ros::CallbackQueue progress_queue_;
  ros::Subscriber progress_sub_;
  std::unique_ptr<ros::AsyncSpinner> progress_spinner_;
  surf_msgs::RewardModel::ConstPtr latest_;
  surf_msgs::RewardLearnerStatus::ConstPtr status_;  // asynchronous: the latest learner status  // asynchronous: the newest model received (installed by take_new_model)
  surf::ExperimentConfig config_;
  RemoteLearnerOptions options_;
  int obs_dim_ = 0, action_dim_ = 0;
  std::unique_ptr<surf::reward::RewardEnsemble> ensemble_;
  std::unique_ptr<RemoteCoverage> coverage_;  // ppe.ext
  // Sending is not part of the learner's observable state (save() flushes): mutable.
  mutable std::vector<surf_msgs::Transition> batch_;
  mutable uint64_t sent_steps_ = 0;
  // Resuming: the steps reward_node already held; the agent's resend of them is acknowledged, not stored again.
  uint64_t held_at_resume_ = 0;
  int rounds_ = 0, total_feedback_ = 0, labelled_feedback_ = 0;
  uint32_t model_version_ = 0;
  surf::nn::Matrix step_features_;
};

}  // namespace surf_agent
