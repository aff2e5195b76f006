// What a pixel run steps (observation = pixels; docs/pixels.md): an environment whose observation is a stack of
// the last rendered frames. The stack, the agent-step count and their save / restore live here; where the frames
// come from is the subclass's: PixelTask renders its own MuJoCo task in this process
// (surf/render/pixel_observation.h), the ROS agent's RemotePixelTask receives them from sim_node
// (surf_agent/src/remote_pixel_task.h). Both give the same bytes for the same seed and actions.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

#include "surf/tasks/task.h"

namespace surf {

struct PixelOptions {
  int size = 84;           // frame side in pixels (square frames), 1 ... 4096
  int action_repeat = 2;   // control steps per agent step, >= 1
  int frame_stack = 3;     // frames per observation, >= 1
  std::string camera;      // empty: pixel_camera(task name)
  bool fast = true;        // the renderer's fast look (RenderOptions::fast): no shadows, reflections or skybox
};

// Throws std::invalid_argument naming the first option out of range.
void check_pixel_options(const PixelOptions& options);

// One agent step's outcome.
struct PixelStep {
  double reward = 0.0;      // the state task's rewards summed over the control steps taken
  int control_steps = 0;    // control steps taken, 1 ... action_repeat (fewer only at the episode end)
  bool time_limit = false;  // the episode reached its time limit in this agent step
  bool diverged = false;    // the physics diverged in this agent step (its frame is black)
  int agent_step = 0;       // agent steps taken in this episode, including this one
  bool done() const { return time_limit || diverged; }
};

// Applies `action` to `task` for up to `action_repeat` control steps, stopping at the episode end, with the
// rewards summed (agent_step is left 0); `divergence`, when given, gets the task's reason for a divergence.
// Throws like Task::step; a throw leaves the task as it was (a later repeat cannot throw: the same action
// passed, and the loop stops at the episode end).
PixelStep repeat_action(Task& task, const Eigen::Ref<const Eigen::VectorXd>& action, int action_repeat,
                        std::string* divergence = nullptr);

// What save_state() keeps: the simulation and the frames of the stack (which earlier states produced and which
// a SimState alone cannot re-create).
struct PixelState {
  SimState sim;
  std::vector<std::uint8_t> stack;  // frame_stack frames, oldest first, each frame_bytes() (empty before reset)
  int agent_step = 0;
};

// Frames are C x H x W = 3 x size x size bytes, channel-major (CHW), row 0 the top of the picture.
// Not thread-safe (one object per thread), like Task.
class PixelEnv {
 public:
  virtual ~PixelEnv() = default;
  PixelEnv(const PixelEnv&) = delete;
  PixelEnv& operator=(const PixelEnv&) = delete;

  // Starts an episode (the task's reset(seed)), takes the first frame and fills the whole stack with it.
  void reset(uint64_t seed);
  // Applies `action` for up to action_repeat control steps, stopping at the episode end, then takes the frame.
  // Throws like Task::step (std::invalid_argument for a bad action, std::logic_error before reset or after the
  // episode is over), leaving everything unchanged.
  PixelStep step(const Eigen::Ref<const Eigen::VectorXd>& action);

  // The latest frame (frame_bytes()).
  const std::vector<std::uint8_t>& frame() const;
  // The current episode's first frame (its reset; e.g. for a recorder). Empty after restore_state() until the
  // next reset.
  const std::vector<std::uint8_t>& first_frame() const { return first_frame_; }
  // The observation: frame_stack frames concatenated on the channel axis, oldest first ((3 * frame_stack) x
  // size x size bytes). After reset, every frame is the reset frame.
  const std::vector<std::uint8_t>& stack() const;
  // The true state observation (Task::observation()).
  Eigen::VectorXd state() const { return task().observation(); }

  PixelState save_state() const;
  // Returns to a saved state of this task with a stack of this geometry, or throws std::invalid_argument
  // naming the mismatch (the current state is then unchanged).
  void restore_state(const PixelState& state);

  // The state task (teacher, logs). Stepping or restoring it directly leaves frame() and stack() showing the
  // old state: go through step() / restore_state() to keep them in line.
  virtual Task& task() = 0;
  virtual const Task& task() const = 0;
  const std::string& camera() const { return camera_; }
  const PixelOptions& options() const { return options_; }
  int size() const { return options_.size; }
  int action_repeat() const { return options_.action_repeat; }
  int frame_stack() const { return options_.frame_stack; }
  int action_dim() const { return task().spec().action_dim; }
  // Bytes of one frame: 3 * size * size (21,168 at 84x84).
  size_t frame_bytes() const { return frame_bytes_; }
  // Agent steps per episode: ceil(control steps per episode / action_repeat) (500 for the DMC tasks at 2).
  int episode_length() const;
  // Agent steps taken in the current episode.
  int agent_step() const { return agent_step_; }
  bool episode_over() const { return task().episode_over(); }

 protected:
  // `options` are checked (std::invalid_argument); `camera` is the resolved camera name.
  PixelEnv(const PixelOptions& options, std::string camera);
  // The task's reset(seed), and its first frame (frame_bytes() CHW bytes) into `frame`.
  virtual void reset_frame(uint64_t seed, std::vector<std::uint8_t>& frame) = 0;
  // One agent step (repeat_action's rules) and the frame after it into `frame` (black when it diverged). On a
  // throw, `frame` and the task must be unchanged.
  virtual PixelStep step_frame(const Eigen::Ref<const Eigen::VectorXd>& action, std::vector<std::uint8_t>& frame) = 0;

 private:
  void push_frame();

  PixelOptions options_;
  std::string camera_;
  size_t frame_bytes_ = 0;
  std::vector<std::uint8_t> frame_;  // CHW
  std::vector<std::uint8_t> first_frame_;
  std::vector<std::uint8_t> stack_;  // oldest first
  int agent_step_ = 0;
  bool started_ = false;
};

}  // namespace surf
