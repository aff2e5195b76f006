// PixelEnv, the base of every pixel environment (PixelTask here, the ROS agent's RemotePixelTask): the stack
// it builds from its subclass's frames, the checks on what a subclass hands over, save / restore. A fake subclass
// stands in for a renderer: frame k of an episode is filled with the byte k.
#include <gtest/gtest.h>

#include <memory>
#include <stdexcept>
#include <vector>

#include "surf/render/pixel_env.h"

namespace surf {
namespace {

class CountingFrames : public PixelEnv {
 public:
  explicit CountingFrames(const PixelOptions& o) : PixelEnv(o, "side"), task_(make_task("walker-walk")) {}
  Task& task() override { return *task_; }
  const Task& task() const override { return *task_; }
  size_t wrong_size = 0;  // > 0: the next frame has this many bytes

 private:
  void reset_frame(uint64_t seed, std::vector<std::uint8_t>& frame) override {
    task_->reset(seed);
    next_ = 0;
    frame.assign(wrong_size ? wrong_size : frame_bytes(), next_++);
  }
  PixelStep step_frame(const Eigen::Ref<const Eigen::VectorXd>& action, std::vector<std::uint8_t>& frame) override {
    const PixelStep out = repeat_action(*task_, action, action_repeat());
    frame.assign(wrong_size ? wrong_size : frame_bytes(), next_++);
    return out;
  }
  std::unique_ptr<Task> task_;
  std::uint8_t next_ = 0;
};

PixelOptions small() {
  PixelOptions o;
  o.size = 4;
  o.action_repeat = 2;
  o.frame_stack = 3;
  return o;
}

TEST(PixelEnv, StacksTheSubclassFramesOldestFirst) {
  CountingFrames env(small());
  env.reset(3);
  const size_t fb = env.frame_bytes();
  EXPECT_EQ(fb, 48u);
  EXPECT_EQ(env.stack(), std::vector<std::uint8_t>(3 * fb, 0));  // the reset frame three times
  EXPECT_EQ(env.first_frame(), std::vector<std::uint8_t>(fb, 0));
  const Eigen::VectorXd action = Eigen::VectorXd::Zero(env.action_dim());
  env.step(action);
  const PixelStep r = env.step(action);
  EXPECT_EQ(r.agent_step, 2);
  EXPECT_EQ(r.control_steps, 2);
  EXPECT_EQ(env.task().episode_step(), 4);
  std::vector<std::uint8_t> expected(3 * fb, 0);
  std::fill(expected.begin() + fb, expected.begin() + 2 * fb, 1);
  std::fill(expected.begin() + 2 * fb, expected.end(), 2);
  EXPECT_EQ(env.stack(), expected);
  EXPECT_EQ(env.frame(), std::vector<std::uint8_t>(fb, 2));
  EXPECT_EQ(env.first_frame(), std::vector<std::uint8_t>(fb, 0));
  EXPECT_EQ(env.episode_length(), 500);
}

TEST(PixelEnv, RefusesFramesOfTheWrongSizeAndStepsBeforeReset) {
  CountingFrames env(small());
  const Eigen::VectorXd action = Eigen::VectorXd::Zero(env.action_dim());
  EXPECT_THROW(env.step(action), std::logic_error);
  env.wrong_size = 47;
  EXPECT_THROW(env.reset(1), std::runtime_error);
  EXPECT_THROW(env.stack(), std::logic_error);  // no episode started
  env.wrong_size = 0;
  env.reset(1);
  env.wrong_size = 49;
  EXPECT_THROW(env.step(action), std::logic_error);
}

TEST(PixelEnv, BadOptionsAndABadActionAreErrors) {
  PixelOptions o = small();
  o.size = 0;
  EXPECT_THROW(CountingFrames{o}, std::invalid_argument);
  o = small();
  o.action_repeat = 0;
  EXPECT_THROW(CountingFrames{o}, std::invalid_argument);
  CountingFrames env(small());
  env.reset(1);
  const std::vector<std::uint8_t> before = env.stack();
  EXPECT_THROW(env.step(Eigen::VectorXd::Zero(2)), std::invalid_argument);  // walker takes 6
  EXPECT_EQ(env.stack(), before);
  EXPECT_EQ(env.agent_step(), 0);
}

TEST(PixelEnv, SaveRestoreKeepsTheStackAndRefusesAnotherGeometry) {
  CountingFrames env(small());
  env.reset(5);
  const Eigen::VectorXd action = Eigen::VectorXd::Constant(env.action_dim(), 0.3);
  env.step(action);
  const PixelState saved = env.save_state();
  env.step(action);
  env.step(action);
  env.restore_state(saved);
  EXPECT_EQ(env.stack(), saved.stack);
  EXPECT_EQ(env.agent_step(), 1);
  EXPECT_TRUE(env.first_frame().empty());  // not known after a restore
  EXPECT_EQ(env.task().save_state().qpos, saved.sim.qpos);
  PixelState other = saved;
  other.stack.pop_back();
  EXPECT_THROW(env.restore_state(other), std::invalid_argument);
  other = saved;
  other.agent_step = 501;
  EXPECT_THROW(env.restore_state(other), std::invalid_argument);
}

}  // namespace
}  // namespace surf
