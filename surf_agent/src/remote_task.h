// A surf_core Task served by a simulator node (surf_sim/sim_node) through its lock-step services: the agent's
// experiment loop runs unchanged on it. Every call is one acknowledged service round trip; nothing is dropped.
// When sim_node dies (the launch respawns it), the call without an answer waits for the new node, puts it into the
// state before that call (~restore) and is repeated: the run continues exactly.
#pragma once

#include <ros/ros.h>
#include <surf_msgs/SimState.h>

#include <surf_msgs/EnvResetPixels.h>
#include <surf_msgs/EnvStep.h>
#include <surf_msgs/EnvStepPixels.h>

#include <future>
#include <string>

#include "surf/tasks/task.h"

namespace surf_agent {

class RemoteTask : public surf::Task {
 public:
  // Waits up to `timeout` seconds (0: forever) for <sim>/info, <sim>/reset and <sim>/step, then reads the spec.
  // (<sim>/restore is looked up only when a resume needs it.)
  RemoteTask(ros::NodeHandle& nh, const std::string& sim_namespace, double timeout);

  const surf::TaskSpec& spec() const override { return spec_; }
  Eigen::VectorXd reset(uint64_t seed) override;
  surf::StepResult step(const Eigen::Ref<const Eigen::VectorXd>& action) override;
  // The step's service call runs on a background thread until finish_step() (the agent updates meanwhile).
  void start_step(const Eigen::Ref<const Eigen::VectorXd>& action) override;
  surf::StepResult finish_step() override;
  Eigen::VectorXd observation() const override;
  // The state the simulator returned last (exact: sim_node sends the full state with every answer).
  surf::SimState save_state() const override;
  // Puts sim_node into `state` (its ~restore service): an agent resuming from its checkpoint.
  void restore_state(const surf::SimState& state) override;
  int episode_step() const override { return episode_step_; }
  bool episode_over() const override { return episode_over_; }

  // observation = pixels: sim_node's ~reset_pixels and ~step_pixels (one agent step: `pixels.action_repeat`
  // control steps and one render there), with the same reconnect rule as reset() and step(); this task's
  // observation, state and episode step follow the answers. A refusal throws std::invalid_argument with
  // sim_node's reason (e.g. a node without a renderer). The answer's frame is not checked here.
  const surf_msgs::EnvResetPixels::Response& reset_pixels(uint64_t seed, const surf_msgs::PixelSettings& pixels);
  const surf_msgs::EnvStepPixels::Response& step_pixels(const Eigen::Ref<const Eigen::VectorXd>& action,
                                                         const surf_msgs::PixelSettings& pixels);

  // The simulator state before the last step (at the observation the action was taken in).
  const surf_msgs::SimState& state_before_last_step() const { return previous_state_; }

  // Times sim_node was found dead and replaced by a new one put into the last state.
  int reconnects() const { return reconnects_; }
  // Step calls so far and the mean wall time the caller waited for each in finish_step() / step() [ms].
  int64_t steps_called() const { return steps_; }
  double mean_wait_ms() const { return steps_ ? 1e3 * wait_s_ / steps_ : 0.0; }

 private:
  template <typename Service>
  void call(ros::ServiceClient& client, Service& srv, const char* what);
  void connect();
  void reconnect(const char* what);
  bool try_restore(const surf_msgs::SimState& state);  // false: no answer (the node is gone)

  ros::NodeHandle nh_;
  std::string namespace_;
  double timeout_ = 0.0;
  int reconnects_ = 0;
  int64_t steps_ = 0;
  double wait_s_ = 0.0;
  ros::ServiceClient reset_, step_, reset_pixels_, step_pixels_;
  surf_msgs::EnvResetPixels pixel_reset_;
  surf_msgs::EnvStepPixels pixel_step_;
  surf::TaskSpec spec_;
  Eigen::VectorXd observation_;
  surf_msgs::SimState state_, previous_state_;
  bool started_ = false, episode_over_ = false;
  int episode_step_ = 0;
  // Last, so destroyed first: a call still in flight finishes before the client and the request go.
  surf_msgs::EnvStep pending_;
  std::future<bool> in_flight_;  // the started step's call
};

}  // namespace surf_agent
