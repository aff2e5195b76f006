#include "surf/render/pixel_observation.h"

#include <algorithm>
#include <stdexcept>
#include <utility>

#include "surf/common/check.h"

namespace surf {
namespace {

bool starts_with(const std::string& s, const std::string& prefix) { return s.rfind(prefix, 0) == 0; }

// Checked before anything is built from them, so the Renderer member never sees a null task.
std::unique_ptr<Task> checked(std::unique_ptr<Task> task, const PixelOptions& o) {
  require(task != nullptr, "PixelTask: no task");
  require(o.size >= 1 && o.size <= 4096, str("PixelTask: frame size must be within 1..4096, got ", o.size));
  require(o.action_repeat >= 1, str("PixelTask: action_repeat must be >= 1, got ", o.action_repeat));
  require(o.frame_stack >= 1, str("PixelTask: frame_stack must be >= 1, got ", o.frame_stack));
  return task;
}

RenderOptions render_options(const PixelOptions& o, const std::string& camera) {
  RenderOptions r;
  r.width = r.height = o.size;
  r.camera = camera;
  r.fast = o.fast;
  return r;
}

}  // namespace

std::string pixel_camera(const std::string& task_name) {
  if (starts_with(task_name, "quadruped-")) return "y";
  return "side";
}

void image_to_chw(const Image& image, std::vector<std::uint8_t>& out) {
  const size_t plane = static_cast<size_t>(image.width) * image.height;
  require(image.rgb.size() == plane * 3,
          str("image_to_chw: ", image.width, "x", image.height, " image has ", image.rgb.size(), " bytes"));
  out.resize(plane * 3);
  const std::uint8_t* src = image.rgb.data();
  std::uint8_t* r = out.data();
  std::uint8_t* g = r + plane;
  std::uint8_t* b = g + plane;
  for (size_t i = 0; i < plane; ++i) {
    r[i] = src[3 * i];
    g[i] = src[3 * i + 1];
    b[i] = src[3 * i + 2];
  }
}

PixelTask::PixelTask(std::unique_ptr<Task> task, const PixelOptions& options)
    : task_(checked(std::move(task), options)),
      options_(options),
      camera_(options.camera.empty() ? pixel_camera(task_->spec().name) : options.camera),
      renderer_(*task_, render_options(options_, camera_)),
      frame_bytes_(static_cast<size_t>(3) * options.size * options.size) {}

PixelTask::PixelTask(const std::string& task_name, const PixelOptions& options)
    : PixelTask(make_task(task_name), options) {}

int PixelTask::episode_length() const {
  const int control = task_->spec().episode_length;
  return (control + options_.action_repeat - 1) / options_.action_repeat;
}

void PixelTask::render_frame(bool black) {
  if (black) {
    // A diverged state may hold non-finite positions, which the renderer refuses; the state task reports zeros.
    frame_.assign(frame_bytes_, 0);
    return;
  }
  image_to_chw(renderer_.render(task_->save_state()), frame_);
}

void PixelTask::push_frame() {
  // Shift the stack one frame towards the front (dropping the oldest) and append the new one.
  std::copy(stack_.begin() + frame_bytes_, stack_.end(), stack_.begin());
  std::copy(frame_.begin(), frame_.end(), stack_.end() - frame_bytes_);
}

void PixelTask::reset(uint64_t seed) {
  task_->reset(seed);
  render_frame(false);
  stack_.resize(frame_bytes_ * options_.frame_stack);
  for (int k = 0; k < options_.frame_stack; ++k) std::copy(frame_.begin(), frame_.end(), stack_.begin() + k * frame_bytes_);
  agent_step_ = 0;
  started_ = true;
}

PixelStep PixelTask::step(const Eigen::Ref<const Eigen::VectorXd>& action) {
  if (!started_) throw std::logic_error("PixelTask: step() before reset()");
  PixelStep out;
  for (int k = 0; k < options_.action_repeat; ++k) {
    // Task::step checks the action and the episode state; a throw on the first repeat leaves everything as it
    // was. Later repeats cannot throw: the same action passed, and the loop stops at the episode end.
    const StepResult r = task_->step(action);
    out.reward += r.reward;
    ++out.control_steps;
    out.time_limit = r.time_limit;
    out.diverged = r.diverged;
    if (r.done()) break;
  }
  render_frame(out.diverged);
  push_frame();
  out.agent_step = ++agent_step_;
  return out;
}

const std::vector<std::uint8_t>& PixelTask::frame() const {
  if (!started_) throw std::logic_error("PixelTask: frame() before reset()");
  return frame_;
}

const std::vector<std::uint8_t>& PixelTask::stack() const {
  if (!started_) throw std::logic_error("PixelTask: stack() before reset()");
  return stack_;
}

PixelState PixelTask::save_state() const {
  if (!started_) throw std::logic_error("PixelTask: save_state() before reset()");
  return {task_->save_state(), stack_, agent_step_};
}

void PixelTask::restore_state(const PixelState& state) {
  const size_t expected = frame_bytes_ * options_.frame_stack;
  require(state.stack.size() == expected,
          str("PixelTask: saved stack has ", state.stack.size(), " bytes, this task's stack (", options_.frame_stack,
              " frames of 3x", options_.size, "x", options_.size, ") has ", expected));
  require(state.agent_step >= 0 && state.agent_step <= episode_length(),
          str("PixelTask: saved agent step ", state.agent_step, " is outside 0..", episode_length()));
  task_->restore_state(state.sim);  // throws, leaving everything unchanged, for another task's state
  stack_ = state.stack;
  frame_.assign(stack_.end() - frame_bytes_, stack_.end());
  agent_step_ = state.agent_step;
  started_ = true;
}

}  // namespace surf
