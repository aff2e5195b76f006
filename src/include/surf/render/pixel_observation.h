// Observations from pixels over a state task (spec/pixels.md §1; docs/rendering.md "Pixel observations and the
// frame replay"): 84x84 RGB frames from the task's pixel camera, rows top to bottom, channel-major (CHW) uint8;
// an action repeat with summed rewards; a stack of the last frames on the channel axis, oldest first.
//
// One agent step = `action_repeat` control steps of the state task (fewer when the episode ends in between) and
// one render; reset renders once. The state task stays reachable: its observation is the true state (teacher,
// logs), its SimState is what save_state() keeps, so a run resumes exactly. The stack and its save / restore are
// PixelEnv's (surf/render/pixel_env.h); the ROS graph's agent gets the same frames from sim_node instead.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "surf/render/pixel_env.h"
#include "surf/render/renderer.h"
#include "surf/tasks/task.h"

namespace surf {

// The camera DMControl-pixel agents (DrQ-v2, SURF-pixel) use for a task: walker-* and cheetah-* "side" (their
// camera_id 0, tracking the centre of mass), quadruped-* "y" (camera_id 2, see models/quadruped_body.xml); any
// other task "side" (every task model has one).
std::string pixel_camera(const std::string& task_name);

// Renders its own MuJoCo task in this process. Not thread-safe (one object per thread), like Task and Renderer.
class PixelTask : public PixelEnv {
 public:
  // Takes over a MuJoCo task made by make_task(). Throws std::invalid_argument for a null or non-MuJoCo task,
  // options out of range or a camera the model does not have (the message lists the cameras),
  // std::runtime_error when no GL context can be made.
  explicit PixelTask(std::unique_ptr<Task> task, const PixelOptions& options = {});
  // make_task(task_name) wrapped.
  explicit PixelTask(const std::string& task_name, const PixelOptions& options = {});

  Task& task() override { return *task_; }
  const Task& task() const override { return *task_; }

 private:
  void reset_frame(uint64_t seed, std::vector<std::uint8_t>& frame) override;
  PixelStep step_frame(const Eigen::Ref<const Eigen::VectorXd>& action, std::vector<std::uint8_t>& frame) override;

  std::unique_ptr<Task> task_;
  Renderer renderer_;
};

// The renderer options of a pixel observation with `camera` (the resolved one): size x size, the fast look.
RenderOptions pixel_render_options(const PixelOptions& options, const std::string& camera);
// The observation frame of `task`'s current state drawn by `renderer` (made with pixel_render_options), or a
// black frame of the renderer's size when the step `diverged` (a diverged state may hold non-finite positions,
// which the renderer refuses). PixelTask and sim_node's ~step_pixels draw with this.
Image pixel_frame(Renderer& renderer, const Task& task, bool diverged);

// An Image (HWC, rows top to bottom) as CHW bytes into `out` (resized to 3 * width * height).
void image_to_chw(const Image& image, std::vector<std::uint8_t>& out);

}  // namespace surf
