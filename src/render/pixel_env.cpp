#include "surf/render/pixel_env.h"

#include <algorithm>
#include <stdexcept>
#include <utility>

#include "surf/common/check.h"

namespace surf {

void check_pixel_options(const PixelOptions& o) {
  require(o.size >= 1 && o.size <= 4096, str("PixelTask: frame size must be within 1..4096, got ", o.size));
  require(o.action_repeat >= 1, str("PixelTask: action_repeat must be >= 1, got ", o.action_repeat));
  require(o.frame_stack >= 1, str("PixelTask: frame_stack must be >= 1, got ", o.frame_stack));
}

PixelStep repeat_action(Task& task, const Eigen::Ref<const Eigen::VectorXd>& action, int action_repeat,
                        std::string* divergence) {
  PixelStep out;
  for (int k = 0; k < action_repeat; ++k) {
    const StepResult r = task.step(action);
    out.reward += r.reward;
    ++out.control_steps;
    out.time_limit = r.time_limit;
    out.diverged = r.diverged;
    if (r.diverged && divergence) *divergence = r.divergence;
    if (r.done()) break;
  }
  return out;
}

PixelEnv::PixelEnv(const PixelOptions& options, std::string camera)
    : options_(options),
      camera_(std::move(camera)),
      frame_bytes_((check_pixel_options(options), static_cast<size_t>(3) * options.size * options.size)) {}

int PixelEnv::episode_length() const {
  const int control = task().spec().episode_length;
  return (control + options_.action_repeat - 1) / options_.action_repeat;
}

void PixelEnv::push_frame() {
  // Shift the stack one frame towards the front (dropping the oldest) and append the new one.
  std::copy(stack_.begin() + frame_bytes_, stack_.end(), stack_.begin());
  std::copy(frame_.begin(), frame_.end(), stack_.end() - frame_bytes_);
}

void PixelEnv::reset(uint64_t seed) {
  std::vector<std::uint8_t> first;
  reset_frame(seed, first);
  if (first.size() != frame_bytes_)
    throw std::runtime_error(str("pixel task: the first frame has ", first.size(), " bytes, expected ", frame_bytes_,
                                 " (3x", options_.size, "x", options_.size, ")"));
  frame_ = std::move(first);
  first_frame_ = frame_;
  stack_.resize(frame_bytes_ * options_.frame_stack);
  for (int k = 0; k < options_.frame_stack; ++k) std::copy(frame_.begin(), frame_.end(), stack_.begin() + k * frame_bytes_);
  agent_step_ = 0;
  started_ = true;
}

PixelStep PixelEnv::step(const Eigen::Ref<const Eigen::VectorXd>& action) {
  if (!started_) throw std::logic_error("PixelTask: step() before reset()");
  PixelStep out = step_frame(action, frame_);
  if (frame_.size() != frame_bytes_)  // subclasses check what they receive; this guards the stack's geometry
    throw std::logic_error(str("pixel task: a frame of ", frame_.size(), " bytes, expected ", frame_bytes_));
  push_frame();
  out.agent_step = ++agent_step_;
  return out;
}

const std::vector<std::uint8_t>& PixelEnv::frame() const {
  if (!started_) throw std::logic_error("PixelTask: frame() before reset()");
  return frame_;
}

const std::vector<std::uint8_t>& PixelEnv::stack() const {
  if (!started_) throw std::logic_error("PixelTask: stack() before reset()");
  return stack_;
}

PixelState PixelEnv::save_state() const {
  if (!started_) throw std::logic_error("PixelTask: save_state() before reset()");
  return {task().save_state(), stack_, agent_step_};
}

void PixelEnv::restore_state(const PixelState& state) {
  const size_t expected = frame_bytes_ * options_.frame_stack;
  require(state.stack.size() == expected,
          str("PixelTask: saved stack has ", state.stack.size(), " bytes, this task's stack (", options_.frame_stack,
              " frames of 3x", options_.size, "x", options_.size, ") has ", expected));
  require(state.agent_step >= 0 && state.agent_step <= episode_length(),
          str("PixelTask: saved agent step ", state.agent_step, " is outside 0..", episode_length()));
  task().restore_state(state.sim);  // throws, leaving everything unchanged, for another task's state
  stack_ = state.stack;
  frame_.assign(stack_.end() - frame_bytes_, stack_.end());
  first_frame_.clear();
  agent_step_ = state.agent_step;
  started_ = true;
}

}  // namespace surf
