// observation = pixels through the graph (docs/pixels.md, docs/ros_graph.md): the pixel environment of the
// agent's DrQ-v2 loop, whose frames sim_node renders. Each agent step is one ~step_pixels call (action_repeat
// control steps and a render in sim_node); the frame stack, its save / restore and the agent-step count are the
// core's (surf::PixelEnv), so the loop runs unchanged and gets the bytes an in-process PixelTask makes.
// A resumed agent puts sim_node into its checkpoint's state (~restore) and keeps its own stack; a respawned
// sim_node is put back by the RemoteTask underneath before the call is repeated.
#pragma once

#include <ros/ros.h>
#include <surf_msgs/PixelSettings.h>

#include <memory>
#include <string>

#include "remote_task.h"
#include "surf/render/pixel_env.h"

namespace surf_agent {

class RemotePixelTask : public surf::PixelEnv {
 public:
  // `task` is the run's RemoteTask; `options` are the run's (surf::pixel_options(config)); an empty camera is the
  // task's pixel camera. Throws std::runtime_error when the simulator has no ~reset_pixels / ~step_pixels
  // after `timeout` seconds (0: wait forever), std::invalid_argument for bad options.
  RemotePixelTask(std::unique_ptr<RemoteTask> task, const surf::PixelOptions& options, const std::string& sim_namespace,
                  double timeout);

  surf::Task& task() override { return *task_; }
  const surf::Task& task() const override { return *task_; }
  const RemoteTask& remote() const { return *task_; }
  // The settings sent with every call (the resolved camera).
  const surf_msgs::PixelSettings& settings() const { return settings_; }

 private:
  void reset_frame(uint64_t seed, std::vector<std::uint8_t>& frame) override;
  surf::PixelStep step_frame(const Eigen::Ref<const Eigen::VectorXd>& action, std::vector<std::uint8_t>& frame) override;

  std::unique_ptr<RemoteTask> task_;
  surf_msgs::PixelSettings settings_;
};

}  // namespace surf_agent
