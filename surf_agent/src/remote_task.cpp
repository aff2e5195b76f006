#include "remote_task.h"

#include <surf_msgs/EnvInfo.h>
#include <surf_msgs/EnvReset.h>
#include <surf_msgs/EnvStep.h>
#include <surf_msgs/RestoreState.h>

#include <stdexcept>

#include "surf/common/check.h"
#include "surf_sim/sim_state_conversion.h"

namespace surf_agent {

RemoteTask::RemoteTask(ros::NodeHandle& nh, const std::string& sim_namespace, double timeout)
    : namespace_(sim_namespace) {
  const ros::Duration wait = timeout > 0 ? ros::Duration(timeout) : ros::Duration(-1);
  for (const char* name : {"/info", "/reset", "/step"}) {
    if (!ros::service::waitForService(sim_namespace + name, wait))
      throw std::runtime_error(surf::str("simulator service ", sim_namespace, name, " not available after ", timeout,
                                         " s (is sim_node running?)"));
  }
  surf_msgs::EnvInfo info;
  if (!ros::service::call(sim_namespace + "/info", info))
    throw std::runtime_error("simulator " + sim_namespace + ": ~info call failed");
  spec_.name = info.response.task;
  spec_.domain = info.response.task.substr(0, info.response.task.find('-'));
  spec_.obs_dim = static_cast<int>(info.response.obs_dim);
  int offset = 0;
  for (size_t i = 0; i < info.response.obs_block_names.size(); ++i) {
    spec_.obs_blocks.push_back({info.response.obs_block_names[i], offset, int(info.response.obs_block_sizes.at(i))});
    offset += static_cast<int>(info.response.obs_block_sizes[i]);
  }
  spec_.action_dim = static_cast<int>(info.response.action_dim);
  spec_.actuator_names = info.response.actuator_names;
  spec_.episode_length = static_cast<int>(info.response.episode_length);
  spec_.control_timestep = info.response.control_timestep;
  // Persistent connections: one TCP connection for the whole run (a reconnect per step costs ~1 ms).
  reset_ = nh.serviceClient<surf_msgs::EnvReset>(sim_namespace + "/reset", true);
  step_ = nh.serviceClient<surf_msgs::EnvStep>(sim_namespace + "/step", true);
}

template <typename Service>
void RemoteTask::call(ros::ServiceClient& client, Service& srv, const char* what) {
  // A lock-step call is not repeated blindly (the simulator may have stepped): a lost connection is an error.
  if (!client.call(srv))
    throw std::runtime_error(surf::str("simulator ", namespace_, ": ", what, " call failed (sim_node gone?)"));
  if (!srv.response.ok) throw std::invalid_argument(surf::str("simulator ", namespace_, ": ", srv.response.error));
}

Eigen::VectorXd RemoteTask::reset(uint64_t seed) {
  surf_msgs::EnvReset srv;
  srv.request.seed = seed;
  call(reset_, srv, "reset");
  observation_ = Eigen::Map<const Eigen::VectorXd>(srv.response.observation.data(), srv.response.observation.size());
  previous_state_ = state_ = srv.response.state;
  started_ = true;
  episode_over_ = false;
  episode_step_ = 0;
  return observation_;
}

surf::StepResult RemoteTask::step(const Eigen::Ref<const Eigen::VectorXd>& action) {
  start_step(action);
  return finish_step();
}

void RemoteTask::start_step(const Eigen::Ref<const Eigen::VectorXd>& action) {
  if (!started_ || episode_over_) throw std::logic_error("remote task: step before reset or after the episode's end");
  if (in_flight_.valid()) throw std::logic_error("remote task: start_step() twice without finish_step()");
  pending_ = surf_msgs::EnvStep();
  pending_.request.action.assign(action.data(), action.data() + action.size());
  in_flight_ = std::async(std::launch::async, [this] { return step_.call(pending_); });
}

surf::StepResult RemoteTask::finish_step() {
  if (!in_flight_.valid()) throw std::logic_error("remote task: finish_step() without start_step()");
  const ros::WallTime start = ros::WallTime::now();
  const bool called = in_flight_.get();
  wait_s_ += (ros::WallTime::now() - start).toSec();
  ++steps_;
  // A lock-step call is not repeated blindly (the simulator may have stepped): a lost connection is an error.
  if (!called) throw std::runtime_error(surf::str("simulator ", namespace_, ": step call failed (sim_node gone?)"));
  if (!pending_.response.ok) throw std::invalid_argument(surf::str("simulator ", namespace_, ": ", pending_.response.error));
  const auto& r = pending_.response;
  surf::StepResult result;
  result.observation = Eigen::Map<const Eigen::VectorXd>(r.observation.data(), r.observation.size());
  result.reward = r.reward;
  result.success = r.success;
  result.time_limit = r.time_limit;
  result.diverged = r.diverged;
  result.divergence = r.divergence;
  result.episode_step = static_cast<int>(r.episode_step);
  observation_ = result.observation;
  previous_state_ = std::move(state_);
  state_ = r.state;
  episode_step_ = result.episode_step;
  episode_over_ = result.done();
  return result;
}

Eigen::VectorXd RemoteTask::observation() const {
  if (!started_) throw std::logic_error("remote task: no observation before reset");
  return observation_;
}

surf::SimState RemoteTask::save_state() const {
  if (!started_) throw std::logic_error("remote task: no state before reset");
  return surf_sim::from_msg(state_);
}

void RemoteTask::restore_state(const surf::SimState& state) {
  if (in_flight_.valid()) throw std::logic_error("remote task: restore_state() while a step is in flight");
  surf_msgs::RestoreState srv;
  srv.request.state = surf_sim::to_msg(state);
  if (!ros::service::call(namespace_ + "/restore", srv))
    throw std::runtime_error(surf::str("simulator ", namespace_, ": restore call failed (sim_node gone, or one "
                                       "without ~restore?)"));
  if (!srv.response.ok) throw std::invalid_argument(surf::str("simulator ", namespace_, ": ", srv.response.error));
  observation_ = Eigen::Map<const Eigen::VectorXd>(srv.response.observation.data(), srv.response.observation.size());
  previous_state_ = state_ = srv.request.state;
  started_ = true;
  episode_over_ = state.episode_over;
  episode_step_ = state.episode_step;
}

}  // namespace surf_agent
