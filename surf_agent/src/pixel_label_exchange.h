// A pixel PEBBLE / SURF run answered by a teacher outside agent_node (teacher human or external; docs/pixels.md,
// "Human and outside teachers"): the pixel reward model still trains here, on the frame replay, and this class is
// the run's labeller. For each session it publishes the asked pairs as a latched QueryRound on the topic the GUI
// and outside teachers already read, serves SubmitLabels with reward_node's rules (surf::PixelQueryBook), publishes
// every accepted label, RewardLearnerStatus and RewardLearnerProgress, and blocks until every query has an
// answer. The frame replay holds no simulator states, so this keeps the states (and true observations) of the
// training steps of the episodes a query can come from, for the GUI's clips. Only ROS glue here.
#pragma once

#include <ros/ros.h>
#include <surf_msgs/PreferenceLabel.h>
#include <surf_msgs/QueryRound.h>
#include <surf_msgs/SimState.h>
#include <surf_msgs/SubmitLabels.h>

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "surf/loop/experiment.h"
#include "surf/loop/pixel_labeller.h"
#include "surf/loop/pixel_query_book.h"
#include "surf/loop/pixel_query_states.h"
#include "surf/loop/reward_learning.h"

namespace surf_agent {

struct PixelLabelExchangeOptions {
  std::string queries_topic, labels_topic, submit_service, status_topic, progress_topic;
  bool send_true_rewards = false;  // an outside scripted teacher may get them; a human never
  double status_period = 1.0;      // [s] between RewardLearnerStatus messages while waiting
  double wait_log_period = 10.0;   // [s] between "waiting for the teacher" lines without a new answer
};

class PixelLabelExchange {
 public:
  // `experiment` (a pixel pebble / surf run) must outlive this; its counters go into the status messages.
  PixelLabelExchange(ros::NodeHandle& nh, const surf::Experiment& experiment, const PixelLabelExchangeOptions& o);

  // A training step: the state the action was taken in and the true observation, of run episode `episode`
  // (the frame replay's episode id) at `episode_step`. Keeps the latest feedback.pool + 1 episodes.
  void record_step(uint64_t episode, int episode_step, const float* obs, int obs_dim,
                   const surf_msgs::SimState& state_before);
  // The recorded steps go into every checkpoint (kStatesFile) and come back on a resume, so that queries from
  // the episodes before it still carry states. load_states() warns and keeps none for a checkpoint without it
  // (written before this file existed) and throws for a corrupt one.
  static constexpr const char* kStatesFile = "pixel_query_states.ckpt";
  void save_states(const std::string& checkpoint_folder) const;
  void load_states(const std::string& checkpoint_folder);
  // The labeller (surf::PixelLabeller): one session's queries out, the answers back (EQUAL and SKIP as no label).
  std::vector<int> label(const surf::PixelLabelRequest& request);
  // The reward training's end, from the experiment (the GUI's progress line).
  void on_learner_progress(const surf::LearnerProgress& p);
  // The status about every status_period (between steps) and on every change.
  void publish_status_if_due();

 private:
  bool submit(surf_msgs::SubmitLabels::Request& req, surf_msgs::SubmitLabels::Response& res);
  std::string check(const surf_msgs::PreferenceLabel& label) const;  // "" = storable
  surf_msgs::Segment segment(const surf::rl::FrameReplay& replay, const surf::PixelQuerySpec& spec,
                             const surf::PixelSegment& s) const;
  void publish_status();
  void publish_progress();

  const surf::Experiment& experiment_;
  PixelLabelExchangeOptions options_;
  int rounds_planned_ = 0;
  surf::PixelQueryStates states_;  // the latest feedback.pool + 1 episodes, saved with every checkpoint
  surf::PixelQueryBook book_;
  uint32_t next_round_ = 0;  // the open session, or the next one
  ros::WallTime stage_start_, last_status_;
  ros::Publisher queries_pub_, labels_pub_, status_pub_, progress_pub_;
  ros::ServiceServer submit_srv_;
};

}  // namespace surf_agent
