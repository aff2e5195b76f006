// Observations from pixels over a state task (spec/pixels.md §1; docs/rendering.md "Pixel observations and the
// frame replay"): 84x84 RGB frames from the task's pixel camera, rows top to bottom, channel-major (CHW) uint8;
// an action repeat with summed rewards; a stack of the last frames on the channel axis, oldest first.
//
// One agent step = `action_repeat` control steps of the state task (fewer when the episode ends in between) and
// one render; reset renders once. The state task stays reachable: its observation is the true state (teacher,
// logs), its SimState is what save_state() keeps, so a run resumes exactly.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "surf/render/renderer.h"
#include "surf/tasks/task.h"

namespace surf {

// The camera DMControl-pixel agents (DrQ-v2, SURF-pixel) use for a task: walker-* and cheetah-* "side" (their
// camera_id 0, tracking the centre of mass), quadruped-* "y" (camera_id 2, see models/quadruped_body.xml); any
// other task "side" (every task model has one).
std::string pixel_camera(const std::string& task_name);

struct PixelOptions {
  int size = 84;           // frame side in pixels (square frames), 1 ... 4096
  int action_repeat = 2;   // control steps per agent step, >= 1
  int frame_stack = 3;     // frames per observation, >= 1
  std::string camera;      // empty: pixel_camera(task name)
  bool fast = true;        // the renderer's fast look (RenderOptions::fast): no shadows, reflections or skybox
};

// One agent step's outcome.
struct PixelStep {
  double reward = 0.0;      // the state task's rewards summed over the control steps taken
  int control_steps = 0;    // control steps taken, 1 ... action_repeat (fewer only at the episode end)
  bool time_limit = false;  // the episode reached its time limit in this agent step
  bool diverged = false;    // the physics diverged in this agent step (its frame is black)
  int agent_step = 0;       // agent steps taken in this episode, including this one
  bool done() const { return time_limit || diverged; }
};

// What save_state() keeps: the simulation and the frames of the stack (which earlier states produced and which
// a SimState alone cannot re-create).
struct PixelState {
  SimState sim;
  std::vector<std::uint8_t> stack;  // frame_stack frames, oldest first, each frame_bytes() (empty before reset)
  int agent_step = 0;
};

// Not thread-safe (one object per thread), like Task and Renderer.
class PixelTask {
 public:
  // Takes over a MuJoCo task made by make_task(). Throws std::invalid_argument for a null or non-MuJoCo task,
  // options out of range or a camera the model does not have (the message lists the cameras),
  // std::runtime_error when no GL context can be made.
  explicit PixelTask(std::unique_ptr<Task> task, const PixelOptions& options = {});
  // make_task(task_name) wrapped.
  explicit PixelTask(const std::string& task_name, const PixelOptions& options = {});

  // Starts an episode (Task::reset(seed)), renders the first frame and fills the whole stack with it.
  void reset(uint64_t seed);
  // Applies `action` for up to action_repeat control steps, stopping at the episode end, then renders.
  // Throws like Task::step (std::invalid_argument for a bad action, std::logic_error before reset or after
  // the episode is over).
  PixelStep step(const Eigen::Ref<const Eigen::VectorXd>& action);

  // The latest frame, C x H x W = 3 x size x size bytes, row 0 the top of the picture.
  const std::vector<std::uint8_t>& frame() const;
  // The observation: frame_stack frames concatenated on the channel axis, oldest first ((3 * frame_stack) x
  // size x size bytes). After reset, every frame is the reset frame.
  const std::vector<std::uint8_t>& stack() const;
  // The true state observation (Task::observation()).
  Eigen::VectorXd state() const { return task_->observation(); }

  PixelState save_state() const;
  // Returns to a saved state of this task with a stack of this geometry, or throws std::invalid_argument
  // naming the mismatch (the current state is then unchanged).
  void restore_state(const PixelState& state);

  // The state task (teacher, logs, rendering other views). Stepping or restoring it directly leaves frame()
  // and stack() showing the old state: go through step() / restore_state() to keep them in line.
  Task& task() { return *task_; }
  const Task& task() const { return *task_; }
  const std::string& camera() const { return camera_; }
  int size() const { return options_.size; }
  int action_repeat() const { return options_.action_repeat; }
  int frame_stack() const { return options_.frame_stack; }
  int action_dim() const { return task_->spec().action_dim; }
  // Bytes of one frame: 3 * size * size (21,168 at 84x84).
  size_t frame_bytes() const { return frame_bytes_; }
  // Agent steps per episode: ceil(control steps per episode / action_repeat) (500 for the DMC tasks at 2).
  int episode_length() const;
  // Agent steps taken in the current episode.
  int agent_step() const { return agent_step_; }
  bool episode_over() const { return task_->episode_over(); }

 private:
  void render_frame(bool black);
  void push_frame();

  std::unique_ptr<Task> task_;
  PixelOptions options_;
  std::string camera_;
  Renderer renderer_;
  size_t frame_bytes_ = 0;
  std::vector<std::uint8_t> frame_;  // CHW
  std::vector<std::uint8_t> stack_;  // oldest first
  int agent_step_ = 0;
  bool started_ = false;
};

// An Image (HWC, rows top to bottom) as CHW bytes into `out` (resized to 3 * width * height).
void image_to_chw(const Image& image, std::vector<std::uint8_t>& out);

}  // namespace surf
