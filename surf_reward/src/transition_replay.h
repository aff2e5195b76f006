// Replays a recorded run into a live reward_node: the run's bag is played with `rosbag play --clock` and its
// /surf/transitions go through the same calls the agent makes (AddTransitions in batches, a waited-for
// RunFeedbackRound at each planned step of the run's schedule), so a live teacher answers the queries and the
// node trains the run's reward models again, e.g. with another teacher node. Same teacher, same configuration:
// the same models as the recorded run. The replay ends when the run's last step is in and every planned round
// is answered, or when the bag stops early (no transition for idle_timeout seconds, no round open).
#pragma once

#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <surf_msgs/AddTransitions.h>
#include <surf_msgs/FeedbackRoundResult.h>
#include <surf_msgs/Transition.h>

#include <atomic>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "surf/loop/feedback_plan.h"

namespace surf_reward {

class RewardLearnerBridge;

class TransitionReplay {
 public:
  // Subscribes at once, before the bridge waits for /surf/config, so that `rosbag play --wait-for-subscribers`
  // starts; transitions wait in the queue until start(). Throws when the output folder already holds a replay.
  TransitionReplay(ros::NodeHandle& nh, ros::NodeHandle& private_nh);
  ~TransitionReplay();
  void start(RewardLearnerBridge& bridge);  // the bridge has the run's configuration
  // Called from the main thread until it returns true: checks the idle timeout.
  bool finished();
  bool failed() const { return failed_; }

 private:
  void on_transition(const surf_msgs::Transition::ConstPtr& msg);
  bool flush();                    // the batch to the bridge; false (and failed) when refused
  bool run_round(uint64_t step);  // a waited-for round at `step`
  void fail(const std::string& why);
  void finish(const std::string& how);  // writes the output folder and replay.json

  std::string output_;
  double idle_timeout_ = 60.0;
  size_t batch_steps_ = 1000;

  ros::CallbackQueue queue_;  // its own queue and thread: transitions in order, rounds block only this thread
  std::unique_ptr<ros::AsyncSpinner> spinner_;
  ros::Subscriber sub_;
  RewardLearnerBridge* bridge_ = nullptr;
  std::vector<surf::PlannedRound> plan_;
  size_t next_round_ = 0;
  int64_t run_steps_ = 0;

  std::mutex mutex_;  // what finished() reads
  uint64_t expected_step_ = 0;
  surf_msgs::AddTransitions::Request batch_;
  std::deque<double> recent_true_returns_{0.0};  // as Experiment: a 0 at the very first reset, then 10 at most
  double episode_return_ = 0.0;
  std::vector<surf_msgs::FeedbackRoundResult> rounds_;
  ros::WallTime last_message_, first_message_, last_progress_;
  bool started_ = false, done_ = false;
  std::atomic<bool> failed_{false};
  std::string error_;
};

}  // namespace surf_reward
