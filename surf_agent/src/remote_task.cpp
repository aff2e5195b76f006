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
    : nh_(nh), namespace_(sim_namespace), timeout_(timeout) {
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
  connect();
}

void RemoteTask::connect() {
  // Persistent connections: one TCP connection for the whole run (a reconnect per step costs ~1 ms).
  reset_ = nh_.serviceClient<surf_msgs::EnvReset>(namespace_ + "/reset", true);
  step_ = nh_.serviceClient<surf_msgs::EnvStep>(namespace_ + "/step", true);
  reset_pixels_ = nh_.serviceClient<surf_msgs::EnvResetPixels>(namespace_ + "/reset_pixels", true);
  step_pixels_ = nh_.serviceClient<surf_msgs::EnvStepPixels>(namespace_ + "/step_pixels", true);
}

void RemoteTask::reconnect(const char* what) {
  // sim_node died (the launch respawns it): wait for the new one, then put it back into this task's last state
  // (the state before the call that got no answer), so that the call repeated next continues the run exactly.
  ROS_WARN("remote task: the simulator %s did not answer a %s call; waiting for it to come back",
           namespace_.c_str(), what);
  // The dead node's services stay registered with the master until its successor registers them again, so
  // "available" is not enough: retry the restore itself until it is answered.
  const ros::WallTime start = ros::WallTime::now();
  const Eigen::VectorXd observation = observation_;  // stays the one the old node sent (Meta-world stacks frames)
  for (;;) {
    if (!ros::ok()) throw std::runtime_error(surf::str("simulator ", namespace_, ": shutdown while reconnecting"));
    if (timeout_ > 0 && (ros::WallTime::now() - start).toSec() > timeout_)
      throw std::runtime_error(surf::str("simulator ", namespace_, ": ", what, " call failed and no sim_node came ",
                                         "back within ", timeout_, " s (sim_node gone?)"));
    bool ready = true;
    for (const char* name : {"/reset", "/step", "/restore"})
      ready = ready && ros::service::waitForService(namespace_ + name, ros::Duration(1.0));
    if (ready && (!started_ || try_restore(state_))) break;
    ros::WallDuration(0.2).sleep();
  }
  observation_ = observation;
  connect();
  ++reconnects_;
  ROS_WARN("remote task: simulator %s is back (reconnect %d); repeating the %s call", namespace_.c_str(),
           reconnects_, what);
}

template <typename Service>
void RemoteTask::call(ros::ServiceClient& client, Service& srv, const char* what) {
  // A lock-step call is not repeated blindly (the simulator may have stepped): only after the simulator was put
  // back into the state before it (reconnect).
  while (!client.call(srv)) {
    if (!ros::ok()) throw std::runtime_error(surf::str("simulator ", namespace_, ": ", what, " call failed (shutdown)"));
    reconnect(what);
  }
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
  bool called = in_flight_.get();
  while (!called) {  // sim_node died: its successor is put into the state before this step, which is repeated
    if (!ros::ok()) throw std::runtime_error(surf::str("simulator ", namespace_, ": step call failed (shutdown)"));
    reconnect("step");
    called = step_.call(pending_);
  }
  wait_s_ += (ros::WallTime::now() - start).toSec();
  ++steps_;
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

const surf_msgs::EnvResetPixels::Response& RemoteTask::reset_pixels(uint64_t seed,
                                                                     const surf_msgs::PixelSettings& pixels) {
  if (in_flight_.valid()) throw std::logic_error("remote task: reset_pixels() while a step is in flight");
  pixel_reset_ = surf_msgs::EnvResetPixels();
  pixel_reset_.request.seed = seed;
  pixel_reset_.request.pixels = pixels;
  call(reset_pixels_, pixel_reset_, "reset_pixels");
  const auto& r = pixel_reset_.response;
  observation_ = Eigen::Map<const Eigen::VectorXd>(r.observation.data(), r.observation.size());
  previous_state_ = state_ = r.state;
  started_ = true;
  episode_over_ = false;
  episode_step_ = 0;
  return r;
}

const surf_msgs::EnvStepPixels::Response& RemoteTask::step_pixels(const Eigen::Ref<const Eigen::VectorXd>& action,
                                                                   const surf_msgs::PixelSettings& pixels) {
  if (!started_ || episode_over_) throw std::logic_error("remote task: step before reset or after the episode's end");
  if (in_flight_.valid()) throw std::logic_error("remote task: step_pixels() while a step is in flight");
  pixel_step_ = surf_msgs::EnvStepPixels();
  pixel_step_.request.action.assign(action.data(), action.data() + action.size());
  pixel_step_.request.pixels = pixels;
  const ros::WallTime start = ros::WallTime::now();
  call(step_pixels_, pixel_step_, "step_pixels");
  wait_s_ += (ros::WallTime::now() - start).toSec();
  ++steps_;
  const auto& r = pixel_step_.response;
  observation_ = Eigen::Map<const Eigen::VectorXd>(r.observation.data(), r.observation.size());
  previous_state_ = std::move(state_);
  state_ = r.state;
  episode_step_ = static_cast<int>(r.episode_step);
  episode_over_ = r.time_limit || r.diverged;
  return r;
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
  if (!try_restore(surf_sim::to_msg(state)))
    throw std::runtime_error(surf::str("simulator ", namespace_, ": restore call failed (sim_node gone, or one "
                                       "without ~restore?)"));
}

bool RemoteTask::try_restore(const surf_msgs::SimState& state) {
  surf_msgs::RestoreState srv;
  srv.request.state = state;
  if (!ros::service::call(namespace_ + "/restore", srv)) return false;
  if (!srv.response.ok) throw std::invalid_argument(surf::str("simulator ", namespace_, ": ", srv.response.error));
  observation_ = Eigen::Map<const Eigen::VectorXd>(srv.response.observation.data(), srv.response.observation.size());
  previous_state_ = state_ = srv.request.state;
  started_ = true;
  episode_over_ = state.episode_over;
  episode_step_ = static_cast<int>(state.episode_step);
  return true;
}

}  // namespace surf_agent
