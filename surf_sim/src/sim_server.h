// The translation between the simulator node's ROS services and a surf_core Task: no physics here.
#pragma once

#include <ros/ros.h>
#include <surf_msgs/EnvInfo.h>
#include <surf_msgs/EnvReset.h>
#include <surf_msgs/EnvResetPixels.h>
#include <surf_msgs/EnvStep.h>
#include <surf_msgs/EnvStepPixels.h>
#include <surf_msgs/RenderSegment.h>
#include <surf_msgs/RestoreState.h>
#include <surf_msgs/SimState.h>

#include <memory>
#include <string>

#include "body_frames.h"
#include "segment_renderer.h"
#include "surf/render/renderer.h"
#include "surf/tasks/task.h"
#include "surf_sim/sim_state_conversion.h"

namespace surf_sim {

class SimServer {
 public:
  // Reads the parameters of config/sim_node.yaml (all required), creates the task and its renderer,
  // advertises ~info, ~reset, ~step, ~reset_pixels, ~step_pixels, ~restore, ~render (and /clock, /tf).
  SimServer(ros::NodeHandle& nh, ros::NodeHandle& private_nh);

  bool info(surf_msgs::EnvInfo::Request& req, surf_msgs::EnvInfo::Response& res);
  bool reset(surf_msgs::EnvReset::Request& req, surf_msgs::EnvReset::Response& res);
  bool step(surf_msgs::EnvStep::Request& req, surf_msgs::EnvStep::Response& res);
  // observation = pixels (docs/pixels.md): the same task stepped action_repeat control steps per call and drawn
  // after each call by the core's pixel renderer (surf::pixel_frame), so the frames equal an in-process run's.
  bool reset_pixels(surf_msgs::EnvResetPixels::Request& req, surf_msgs::EnvResetPixels::Response& res);
  bool step_pixels(surf_msgs::EnvStepPixels::Request& req, surf_msgs::EnvStepPixels::Response& res);
  // The task put into a saved state (an agent resuming from its checkpoint); refused for another task's state.
  bool restore(surf_msgs::RestoreState::Request& req, surf_msgs::RestoreState::Response& res);
  // Draws the given states with the node's own renderer; the simulation stepped by ~step is not touched.
  bool render(surf_msgs::RenderSegment::Request& req, surf_msgs::RenderSegment::Response& res);

 private:
  void publish_clock();
  void after_control_steps(int steps);  // simulated time, /clock and /tf after `steps` control steps
  // The observation renderer of `settings` (made on the first call and again when they change); throws
  // std::invalid_argument for bad settings, std::runtime_error when no GL context can be made.
  surf::Renderer& pixel_renderer(const surf_msgs::PixelSettings& settings);

  std::unique_ptr<surf::Task> task_;
  std::unique_ptr<SegmentRenderer> renderer_;
  std::unique_ptr<BodyFrames> body_frames_;
  std::unique_ptr<surf::Renderer> pixel_renderer_;
  surf_msgs::PixelSettings pixel_settings_;  // pixel_renderer_'s
  int pixel_max_size_ = 0;                   // render_max_size
  bool publish_clock_ = true;
  double sim_time_ = 0.0;  // monotone simulated time over the whole run [s], published on /clock
  uint64_t steps_ = 0, refused_ = 0;
  ros::Publisher clock_pub_;
  ros::ServiceServer info_srv_, reset_srv_, step_srv_, render_srv_, restore_srv_, reset_pixels_srv_, step_pixels_srv_;
};

}  // namespace surf_sim
