// Translates the reward learner's ROS interface into surf_core LearnerSession calls (the protocol state and its
// rules live there): transitions in (acknowledged), feedback rounds on the agent's request (queries out, labels in,
// training), reward-model snapshots out. Here: parameters, messages, publishers, services, the journal and the
// simulator states of the held episodes. Thread-safe: services run on an AsyncSpinner.
#pragma once

#include <ros/ros.h>
#include <std_msgs/String.h>
#include <surf_msgs/AddTransitions.h>
#include <surf_msgs/PreferenceLabel.h>
#include <surf_msgs/QueryRound.h>
#include <surf_msgs/RunFeedbackRound.h>
#include <surf_msgs/SimState.h>
#include <surf_msgs/SubmitLabels.h>

#include <condition_variable>
#include <cstdio>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include "surf/loop/experiment_config.h"
#include "surf/loop/feedback_plan.h"
#include "surf/loop/learner_session.h"
#include "surf/loop/preference_learner.h"
#include "episode_state_log.h"
#include "coverage_model_publisher.h"
#include "learner_progress_publisher.h"
#include "learner_journal.h"

namespace surf_reward {

class RewardLearnerBridge {
 public:
  // Waits for the run's configuration on ~config_topic, builds the learner, advertises everything and
  // publishes the untrained model (version 0). Throws with the reason when something is wrong.
  RewardLearnerBridge(ros::NodeHandle& nh, ros::NodeHandle& private_nh);
  ~RewardLearnerBridge();
  // False when the run's method learns no reward (sac): the node has nothing to do.
  bool active() const { return active_; }
  const surf::ExperimentConfig& config() const { return config_; }
  // Writes <folder>/config.yaml and <folder>/checkpoint/reward.ckpt: a folder that ~initial_model (and
  // reward_model_server) loads.
  void save_model_folder(const std::string& folder);

  bool add_transitions(surf_msgs::AddTransitions::Request& req, surf_msgs::AddTransitions::Response& res);
  bool feedback_round(surf_msgs::RunFeedbackRound::Request& req, surf_msgs::RunFeedbackRound::Response& res);
  bool submit_labels(surf_msgs::SubmitLabels::Request& req, surf_msgs::SubmitLabels::Response& res);

 private:
  // All under mutex_. `live` false: replaying the journal (nothing journaled, published or acknowledged).
  void replay(const std::string& path, const std::string& run_config);
  std::string store_transitions(const surf_msgs::AddTransitions::Request& req, bool live);  // "" = stored
  std::string request_round(const surf_msgs::RunFeedbackRound::Request& req, bool live);    // open or queue
  void build_open_round(bool live);  // open_round_msg_ from the session's open round (published when live)
  std::string check_label(const surf_msgs::PreferenceLabel& label) const;                  // "" = storable
  void accept_label(const surf_msgs::PreferenceLabel& label, bool live);
  void complete_open_round(bool live);
  // The simulator states of both segments of `q` (from episode_states_).
  void attach_states(surf_msgs::SegmentPairQuery& q) const;
  // After a journal replay: the states of the episodes still held, from state_log_ (the journal has none).
  void restore_states_from_log();
  void publish_model();
  void publish_status();
  using Refused = surf::LearnerSession::Refused;
  void refuse(const std::string& reason, Refused what);

  ros::NodeHandle nh_;
  bool active_ = false;
  surf::ExperimentConfig config_;
  std::string commit_, run_folder_;
  std::unique_ptr<surf::PreferenceLearner> learner_;
  int obs_dim_ = 0, action_dim_ = 0, episode_length_ = 0;
  bool send_true_rewards_ = true, send_states_ = true;

  std::mutex mutex_;
  std::condition_variable round_done_;
  std::unique_ptr<surf::LearnerSession> session_;
  uint32_t current_episode_ = 0;
  // Simulator states of the episode store's episodes (same FIFO), for the queries; episode e is
  // episode_states_[e - states_evicted_].
  std::deque<std::vector<surf_msgs::SimState>> episode_states_;
  std::vector<surf_msgs::SimState> current_states_;
  int64_t states_evicted_ = 0;
  std::map<uint64_t, surf_msgs::PreferenceLabel> label_msgs_;  // the stored labels as they came (republished)
  surf_msgs::RunFeedbackRound::Response last_result_;  // the last completed round (answers a resend)
  std::unique_ptr<LearnerJournal> journal_;
  std::unique_ptr<EpisodeStateLog> state_log_;  // with a journal and send_states: <journal>.states/
  bool replayed_ = false;
  surf_msgs::QueryRound open_round_msg_;
  int fault_after_ = 0, fault_count_ = 0;  // tests: exit after that many stored labels (once per marker)
  std::string fault_marker_;

  ros::Publisher queries_pub_, labels_pub_, model_pub_, status_pub_;
  // Progress inside a round (issue 22): the teacher's answers, then the reward model's training steps.
  LearnerProgressPublisher progress_;
  CoverageModelPublisher coverage_pub_;  // ppe.morse: the Morse network with each reward model
  surf::LearnerProgress teacher_progress() const;  // the open round's answers so far
  ros::WallTime teacher_stage_start_;
  ros::ServiceServer transitions_srv_, feedback_srv_, submit_srv_;
  ros::WallTimer status_timer_;
};

}  // namespace surf_reward
