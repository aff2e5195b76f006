// Runs a surf_core Experiment inside a ROS node and translates its events into messages (status, evaluations,
// feedback rounds, transitions, the resolved configuration) and, in process, into the run's bag. In the split
// graph (~graph) the experiment's task is the simulator node and its reward learner is the reward node; the
// schedule, SAC and the replay buffer stay here. No learning logic here.
#pragma once

#include <ros/ros.h>
#include <rosbag/bag.h>

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "surf/common/folder_lock.h"
#include "surf/loop/experiment.h"
#include "surf/loop/run_recorder.h"
#include "pixel_label_exchange.h"
#include "remote_learner.h"
#include "remote_task.h"

namespace surf_agent {

class ExperimentDriver : public surf::ExperimentObserver {
 public:
  // Resolves the configuration from the parameters (throws with the reason when they are wrong).
  ExperimentDriver(ros::NodeHandle& nh, ros::NodeHandle& private_nh);
  ~ExperimentDriver() override;

  // Steps the experiment until it ends or ROS shuts down; returns 0 when the run completed.
  int run();

  void on_episode(const surf::EpisodeSummary& e) override;
  void on_evaluation(const surf::EvaluationSummary& e) override;
  void on_feedback_round(int64_t step, const surf::FeedbackRoundStats& r) override;
  void on_learner_progress(const surf::LearnerProgress& p) override;
  void on_step(int64_t step, const surf::rl::SacUpdateStats* update) override;
  void on_step_end(int64_t steps_done) override;
  void on_transition(const surf::TransitionRecord& t) override;
  // In process: the task's state before every step goes into /surf/transitions, as sim_node's does in the graph.
  bool wants_sim_states() const override { return train_task_ == nullptr; }

 private:
  template <typename M>
  void publish(ros::Publisher& pub, const std::string& topic, const M& msg, bool record = true);
  void publish_status(bool finished);
  // observation = pixels: the frames of transition `t` on /surf/frames (and into the bag with ~record_frames):
  // the episode's reset frame before its first transition, then the frame after the step.
  void publish_frames(const surf::TransitionRecord& t, const surf::PixelEnv& env);

  // The run folder's lock (surf/common/folder_lock.h), taken before anything is written there; declared first,
  // so it goes last.
  std::unique_ptr<surf::FolderLock> folder_lock_;
  std::unique_ptr<surf::Experiment> experiment_;
  std::unique_ptr<surf::RunRecorder> recorder_;
  std::unique_ptr<rosbag::Bag> bag_;      // run.bag: this node's messages and (graph) the other nodes' topics
  std::vector<ros::Subscriber> record_subs_;
  std::map<std::string, boost::shared_ptr<ros::M_string>> bag_headers_;  // per own topic (latching flag)
  ros::Publisher status_pub_, eval_pub_, round_pub_, config_pub_, transition_pub_, frame_pub_;
  const RemoteTask* train_task_ = nullptr;    // graph mode: the simulator behind the experiment's task
  double open_rounds_timeout_ = 0.0;          // async: how long the finished agent waits for open rounds
  const RemoteTask* eval_task_ = nullptr;     //   and behind its evaluation episodes (null in a pixel run)
  bool record_frames_ = true;                 // pixel runs: /surf/frames into run.bag
  RemoteLearner* remote_learner_ = nullptr;   // graph mode, pebble / surf
  std::unique_ptr<PixelLabelExchange> pixel_exchange_;  // pixel pebble / surf answered by a human or outside teacher
  double status_period_ = 1.0;
  ros::WallTime last_status_;
  double last_eval_mean_ = 0.0;
  bool have_eval_ = false;
  bool resuming_ = false;               // ~resume: continuing a run from its checkpoint
  bool checkpoint_after_round_ = false;  // graph: a checkpoint after every feedback round
  bool round_ended_ = false;
};

}  // namespace surf_agent
