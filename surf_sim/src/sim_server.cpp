#include "sim_server.h"

#include <rosgraph_msgs/Clock.h>

#include <exception>
#include <stdexcept>

namespace surf_sim {

SimServer::SimServer(ros::NodeHandle& nh, ros::NodeHandle& private_nh) {
  // No defaults in code: config/sim_node.yaml is the single source (loaded by the launch files).
  std::string task_name;
  if (!private_nh.getParam("task", task_name) || !private_nh.getParam("publish_clock", publish_clock_))
    throw std::invalid_argument("parameters ~task and ~publish_clock are required (load config/sim_node.yaml)");
  task_ = surf::make_task(task_name);  // throws with the list of known tasks
  const auto& spec = task_->spec();
  ROS_INFO("sim_node: task %s (obs %d, action %d, %d steps/episode, control dt %.4f s); publish_clock %s",
           spec.name.c_str(), spec.obs_dim, spec.action_dim, spec.episode_length, spec.control_timestep,
           publish_clock_ ? "true" : "false");
  if (publish_clock_) clock_pub_ = nh.advertise<rosgraph_msgs::Clock>("/clock", 10);
  info_srv_ = private_nh.advertiseService("info", &SimServer::info, this);
  reset_srv_ = private_nh.advertiseService("reset", &SimServer::reset, this);
  step_srv_ = private_nh.advertiseService("step", &SimServer::step, this);
}

bool SimServer::info(surf_msgs::EnvInfo::Request&, surf_msgs::EnvInfo::Response& res) {
  const auto& spec = task_->spec();
  res.task = spec.name;
  res.obs_dim = spec.obs_dim;
  for (const auto& b : spec.obs_blocks) {
    res.obs_block_names.push_back(b.name);
    res.obs_block_sizes.push_back(b.size);
  }
  res.action_dim = spec.action_dim;
  res.actuator_names = spec.actuator_names;
  res.episode_length = spec.episode_length;
  res.control_timestep = spec.control_timestep;
  return true;
}

bool SimServer::reset(surf_msgs::EnvReset::Request& req, surf_msgs::EnvReset::Response& res) {
  try {
    const Eigen::VectorXd obs = task_->reset(req.seed);
    res.observation.assign(obs.data(), obs.data() + obs.size());
    res.state = to_msg(task_->save_state());
    res.ok = true;
  } catch (const std::exception& e) {
    res.ok = false;
    res.error = e.what();
    ROS_WARN("sim_node: reset refused: %s", e.what());
  }
  return true;  // errors travel in the response, so the caller sees the message
}

bool SimServer::step(surf_msgs::EnvStep::Request& req, surf_msgs::EnvStep::Response& res) {
  try {
    const Eigen::Map<const Eigen::VectorXd> action(req.action.data(), static_cast<Eigen::Index>(req.action.size()));
    const surf::StepResult r = task_->step(action);
    res.observation.assign(r.observation.data(), r.observation.data() + r.observation.size());
    res.reward = r.reward;
    res.success = r.success;
    res.time_limit = r.time_limit;
    res.diverged = r.diverged;
    res.divergence = r.divergence;
    res.episode_step = static_cast<uint32_t>(r.episode_step);
    res.state = to_msg(task_->save_state());
    res.ok = true;
    ++steps_;
    sim_time_ += task_->spec().control_timestep;
    if (r.diverged) ROS_WARN("sim_node: simulation diverged (%s); episode ended", r.divergence.c_str());
    publish_clock();
  } catch (const std::exception& e) {
    res.ok = false;
    res.error = e.what();
    ++refused_;
    ROS_WARN_THROTTLE(1.0, "sim_node: step refused (%llu so far): %s", static_cast<unsigned long long>(refused_),
                      e.what());
  }
  return true;
}

void SimServer::publish_clock() {
  if (!publish_clock_) return;
  rosgraph_msgs::Clock clock;
  clock.clock = ros::Time(sim_time_);
  clock_pub_.publish(clock);
}

}  // namespace surf_sim
