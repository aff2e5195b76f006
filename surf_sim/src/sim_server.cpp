#include "sim_server.h"

#include <surf_msgs/node_support.h>

#include "surf/loop/experiment_config.h"
#include "surf/render/pixel_observation.h"
#include "surf_sim/frame_conversion.h"

#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/Image.h>

#include <algorithm>
#include <exception>
#include <stdexcept>

namespace surf_sim {
namespace {

template <typename T>
T required(const ros::NodeHandle& nh, const std::string& name) {
  return surf_msgs::required_param<T>(nh, name, "config/sim_node.yaml");
}

size_t non_negative(int value, const std::string& name) {
  if (value < 0) throw std::invalid_argument("parameter ~" + name + " must not be negative");
  return static_cast<size_t>(value);
}

// The task of the run whose resolved configuration the agent publishes (latched) on ~config_topic.
std::string task_of_run(ros::NodeHandle& nh, ros::NodeHandle& private_nh) {
  const auto topic = required<std::string>(private_nh, "config_topic");
  const double timeout = required<double>(private_nh, "config_timeout");
  ROS_INFO("sim_node: ~task is empty: waiting for the run's configuration on %s", topic.c_str());
  return surf::parse_resolved_config_text(surf_msgs::wait_for_run_config(nh, topic, timeout, "sim_node"), topic).task;
}

}  // namespace

SimServer::SimServer(ros::NodeHandle& nh, ros::NodeHandle& private_nh) {
  surf_msgs::log_effective_params(private_nh, "sim_node");
  // No defaults in code: config/sim_node.yaml is the single source (loaded by the launch files).
  std::string task_name = required<std::string>(private_nh, "task");
  if (task_name.empty()) task_name = task_of_run(nh, private_nh);
  publish_clock_ = required<bool>(private_nh, "publish_clock");
  const auto tf_rate = required<double>(private_nh, "tf_rate");
  const auto tf_parent = required<std::string>(private_nh, "tf_parent_frame");
  const auto tf_prefix = required<std::string>(private_nh, "tf_child_prefix");
  surf::RenderOptions look;
  look.width = required<int>(private_nh, "render_width");
  look.height = required<int>(private_nh, "render_height");
  look.camera = required<std::string>(private_nh, "render_camera");
  look.fast = required<bool>(private_nh, "render_fast_look");
  SegmentRenderLimits limits;
  limits.max_side = required<int>(private_nh, "render_max_size");
  pixel_max_size_ = limits.max_side;
  limits.max_states = non_negative(required<int>(private_nh, "render_max_states"), "render_max_states");
  limits.max_renderers =
      non_negative(required<int>(private_nh, "render_max_renderers"), "render_max_renderers");

  task_ = surf::make_task(task_name);  // throws with the list of known tasks
  renderer_ = std::make_unique<SegmentRenderer>(task_name, look, limits);
  body_frames_ = std::make_unique<BodyFrames>(tf_rate, tf_parent, tf_prefix);
  const auto& spec = task_->spec();
  ROS_INFO("sim_node: task %s (obs %d, action %d, %d steps/episode, control dt %.4f s); publish_clock %s",
           spec.name.c_str(), spec.obs_dim, spec.action_dim, spec.episode_length, spec.control_timestep,
           publish_clock_ ? "true" : "false");
  ROS_INFO("sim_node: tf_rate %g Hz of simulated time%s, parent '%s', child frames '%s<body>'", tf_rate,
           tf_rate == 0.0 ? " (disabled)" : "", tf_parent.c_str(), tf_prefix.c_str());
  ROS_INFO(
      "sim_node: render %dx%d camera '%s' %s look; at most %d px per side, %zu states per call, %zu "
      "renderers",
      look.width, look.height, look.camera.c_str(), look.fast ? "fast" : "full", limits.max_side,
      limits.max_states, limits.max_renderers);
  if (!renderer_->available())
    ROS_ERROR("sim_node: no renderer (~render will refuse every call): %s",
              renderer_->unavailable_reason().c_str());
  // A deep queue: on a loaded machine the sending thread lags behind fast steps, and a queue of 10 dropped clocks.
  if (publish_clock_) clock_pub_ = nh.advertise<rosgraph_msgs::Clock>("/clock", 1000);
  info_srv_ = private_nh.advertiseService("info", &SimServer::info, this);
  reset_srv_ = private_nh.advertiseService("reset", &SimServer::reset, this);
  step_srv_ = private_nh.advertiseService("step", &SimServer::step, this);
  render_srv_ = private_nh.advertiseService("render", &SimServer::render, this);
  restore_srv_ = private_nh.advertiseService("restore", &SimServer::restore, this);
  reset_pixels_srv_ = private_nh.advertiseService("reset_pixels", &SimServer::reset_pixels, this);
  step_pixels_srv_ = private_nh.advertiseService("step_pixels", &SimServer::step_pixels, this);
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
    body_frames_->episode_started();
    body_frames_->update(*task_, sim_time_);
  } catch (const std::exception& e) {
    res.ok = false;
    res.error = e.what();
    ROS_WARN("sim_node: reset refused: %s", e.what());
  }
  return true;  // errors travel in the response, so the caller sees the message
}

bool SimServer::step(surf_msgs::EnvStep::Request& req, surf_msgs::EnvStep::Response& res) {
  try {
    const Eigen::Map<const Eigen::VectorXd> action(req.action.data(),
                                                   static_cast<Eigen::Index>(req.action.size()));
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
    body_frames_->update(*task_, sim_time_);
  } catch (const std::exception& e) {
    res.ok = false;
    res.error = e.what();
    ++refused_;
    ROS_WARN_THROTTLE(1.0, "sim_node: step refused (%llu so far): %s",
                      static_cast<unsigned long long>(refused_), e.what());
  }
  return true;
}

surf::Renderer& SimServer::pixel_renderer(const surf_msgs::PixelSettings& settings) {
  const surf::PixelOptions o = from_msg(settings);
  surf::check_pixel_options(o);
  if (o.size > pixel_max_size_)
    throw std::invalid_argument(surf::str("pixel frames of ", o.size, "x", o.size, " px are over render_max_size (",
                                          pixel_max_size_, ")"));
  if (settings.camera.empty()) throw std::invalid_argument("pixel settings name no camera");
  const int episode = task_->spec().episode_length;
  if (o.action_repeat > episode)  // a stranger's huge repeat would otherwise step a whole episode in one call
    throw std::invalid_argument(surf::str("pixel action_repeat ", settings.action_repeat, " is over the episode's ",
                                          episode, " control steps"));
  if (pixel_renderer_ && settings == pixel_settings_) return *pixel_renderer_;
  pixel_renderer_.reset();
  try {  // throws std::invalid_argument (listing the model's cameras) for an unknown camera
    pixel_renderer_ = std::make_unique<surf::Renderer>(*task_, surf::pixel_render_options(o, settings.camera));
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(surf::str("no renderer for pixel observations on this node: ", e.what()));
  }
  pixel_settings_ = settings;
  ROS_INFO("sim_node: pixel observations %ux%u, camera '%s', action repeat %u", settings.size, settings.size,
           settings.camera.c_str(), settings.action_repeat);
  return *pixel_renderer_;
}

bool SimServer::reset_pixels(surf_msgs::EnvResetPixels::Request& req, surf_msgs::EnvResetPixels::Response& res) {
  try {
    surf::Renderer& renderer = pixel_renderer(req.pixels);  // before the reset: a refusal changes nothing
    const Eigen::VectorXd obs = task_->reset(req.seed);
    res.frame = to_image_msg(surf::pixel_frame(renderer, *task_, false), req.pixels.camera);
    res.observation.assign(obs.data(), obs.data() + obs.size());
    res.state = to_msg(task_->save_state());
    res.ok = true;
    body_frames_->episode_started();
    body_frames_->update(*task_, sim_time_);
  } catch (const std::exception& e) {
    res = surf_msgs::EnvResetPixels::Response();
    res.ok = false;
    res.error = e.what();
    ROS_WARN("sim_node: reset_pixels refused: %s", e.what());
  }
  return true;
}

bool SimServer::step_pixels(surf_msgs::EnvStepPixels::Request& req, surf_msgs::EnvStepPixels::Response& res) {
  try {
    surf::Renderer& renderer = pixel_renderer(req.pixels);
    const Eigen::Map<const Eigen::VectorXd> action(req.action.data(),
                                                   static_cast<Eigen::Index>(req.action.size()));
    // Throws before stepping for a bad action or no episode (then nothing changed).
    const surf::PixelStep r =
        surf::repeat_action(*task_, action, static_cast<int>(req.pixels.action_repeat), &res.divergence);
    res.frame = to_image_msg(surf::pixel_frame(renderer, *task_, r.diverged), req.pixels.camera);
    const Eigen::VectorXd obs = task_->observation();
    res.observation.assign(obs.data(), obs.data() + obs.size());
    res.reward = r.reward;
    res.control_steps = static_cast<uint32_t>(r.control_steps);
    res.time_limit = r.time_limit;
    res.diverged = r.diverged;
    res.episode_step = static_cast<uint32_t>(task_->episode_step());
    res.state = to_msg(task_->save_state());
    res.ok = true;
    if (r.diverged) ROS_WARN("sim_node: simulation diverged (%s); episode ended", res.divergence.c_str());
    steps_ += static_cast<uint64_t>(r.control_steps);
    after_control_steps(r.control_steps);
  } catch (const std::exception& e) {
    res = surf_msgs::EnvStepPixels::Response();
    res.ok = false;
    res.error = e.what();
    ++refused_;
    ROS_WARN_THROTTLE(1.0, "sim_node: step_pixels refused (%llu so far): %s",
                      static_cast<unsigned long long>(refused_), e.what());
  }
  return true;
}

void SimServer::after_control_steps(int steps) {
  sim_time_ += steps * task_->spec().control_timestep;
  publish_clock();
  body_frames_->update(*task_, sim_time_);
}

bool SimServer::restore(surf_msgs::RestoreState::Request& req, surf_msgs::RestoreState::Response& res) {
  try {
    task_->restore_state(from_msg(req.state));
    const Eigen::VectorXd obs = task_->observation();
    res.observation.assign(obs.data(), obs.data() + obs.size());
    res.ok = true;
    body_frames_->episode_started();
    body_frames_->update(*task_, sim_time_);
    ROS_INFO("sim_node: state restored (episode step %u)", req.state.episode_step);
  } catch (const std::exception& e) {
    res.ok = false;
    res.error = e.what();
    ROS_WARN("sim_node: restore refused: %s", e.what());
  }
  return true;
}

bool SimServer::render(surf_msgs::RenderSegment::Request& req, surf_msgs::RenderSegment::Response& res) {
  try {
    std::vector<surf::SimState> states;
    states.reserve(req.states.size());
    for (const auto& m : req.states) states.push_back(from_msg(m));
    // uint32 sizes beyond int are far over any limit: clamp so the limit check reports them.
    const auto side = [](uint32_t v) { return static_cast<int>(std::min<uint32_t>(v, 1u << 30)); };
    const std::vector<surf::Image> frames =
        renderer_->render(states, side(req.width), side(req.height), req.camera);
    const std::string camera = req.camera.empty() ? renderer_->defaults().camera : req.camera;
    res.frames.reserve(frames.size());
    for (const auto& f : frames) res.frames.push_back(to_image_msg(f, camera));
    res.ok = true;
  } catch (const std::exception& e) {
    res.ok = false;
    res.error = e.what();
    res.frames.clear();
    ROS_WARN("sim_node: render refused: %s", e.what());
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
