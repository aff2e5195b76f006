// PixelTask: the stated cameras, frame shape and CHW layout, top-down orientation (checked against the scene:
// the floor below the body, nothing above the quadruped's horizon), action repeat summing rewards and stopping at
// the episode end, the frame stack contract, byte-identical frames for a seed, save/restore.
#include "surf/render/pixel_observation.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "surf/common/rng.h"
#include "surf/render/renderer.h"
#include "surf/tasks/task.h"

namespace surf {
namespace {

constexpr int kSide = 84;
constexpr size_t kPlane = kSide * kSide;

std::vector<Eigen::VectorXd> random_actions(int count, int dim, uint64_t seed) {
  Rng rng(seed);
  std::vector<Eigen::VectorXd> actions(count, Eigen::VectorXd(dim));
  for (auto& a : actions)
    for (int i = 0; i < dim; ++i) a[i] = rng.uniform(-1.0, 1.0);
  return actions;
}

// The models' colours: the floor checker is blue-grey (b > r), the bodies' "self" material orange (r > b).
bool floor_pixel(int r, int g, int b) { return b > r + 15 && b > 30 && g >= r; }
bool body_pixel(int r, int g, int b) { return r > b + 60 && r > 100 && g > b; }

struct RowStats {
  double floor_mean_row = 0, body_mean_row = 0;
  int floor_pixels = 0, body_pixels = 0;
};

RowStats row_stats(const std::vector<std::uint8_t>& chw) {
  RowStats s;
  for (int y = 0; y < kSide; ++y)
    for (int x = 0; x < kSide; ++x) {
      const size_t i = static_cast<size_t>(y) * kSide + x;
      const int r = chw[i], g = chw[kPlane + i], b = chw[2 * kPlane + i];
      if (floor_pixel(r, g, b)) {
        s.floor_mean_row += y;
        ++s.floor_pixels;
      }
      if (body_pixel(r, g, b)) {
        s.body_mean_row += y;
        ++s.body_pixels;
      }
    }
  if (s.floor_pixels > 0) s.floor_mean_row /= s.floor_pixels;
  if (s.body_pixels > 0) s.body_mean_row /= s.body_pixels;
  return s;
}

double band_mean(const std::vector<std::uint8_t>& chw, int first_row, int rows) {
  double sum = 0;
  for (int c = 0; c < 3; ++c)
    for (int y = first_row; y < first_row + rows; ++y)
      for (int x = 0; x < kSide; ++x) sum += chw[c * kPlane + static_cast<size_t>(y) * kSide + x];
  return sum / (3.0 * rows * kSide);
}

int floor_fraction_percent(const std::vector<std::uint8_t>& chw, int first_row, int rows) {
  int n = 0;
  for (int y = first_row; y < first_row + rows; ++y)
    for (int x = 0; x < kSide; ++x) {
      const size_t i = static_cast<size_t>(y) * kSide + x;
      n += floor_pixel(chw[i], chw[kPlane + i], chw[2 * kPlane + i]);
    }
  return 100 * n / (rows * kSide);
}

std::vector<std::uint8_t> flipped(const std::vector<std::uint8_t>& chw) {
  std::vector<std::uint8_t> out(chw.size());
  for (int c = 0; c < 3; ++c)
    for (int y = 0; y < kSide; ++y)
      std::copy_n(chw.begin() + c * kPlane + y * kSide, kSide, out.begin() + c * kPlane + (kSide - 1 - y) * kSide);
  return out;
}

// Walker and cheetah, side view: the body is above the floor strip. Quadruped, "y" camera looking down: the
// top rows are beyond the floor (black in the fast look), the bottom rows are floor.
void expect_upright(const std::string& task, const std::vector<std::uint8_t>& frame, const std::string& when) {
  if (task.rfind("quadruped-", 0) == 0) {
    EXPECT_LT(band_mean(frame, 0, 6), 2.0) << task << " " << when << ": the top rows should be empty sky";
    EXPECT_GT(floor_fraction_percent(frame, kSide - 6, 6), 50) << task << " " << when << ": bottom rows not floor";
  } else {
    const RowStats s = row_stats(frame);
    ASSERT_GT(s.floor_pixels, 200) << task << " " << when;
    ASSERT_GT(s.body_pixels, 20) << task << " " << when;
    EXPECT_LT(s.body_mean_row + 5, s.floor_mean_row)
        << task << " " << when << ": the body should be above the floor (rows run top to bottom)";
  }
}

TEST(PixelTask, CamerasAndShapes) {
  EXPECT_EQ(pixel_camera("walker-walk"), "side");
  EXPECT_EQ(pixel_camera("cheetah-run"), "side");
  EXPECT_EQ(pixel_camera("quadruped-walk"), "y");
  PixelTask walker("walker-walk");
  EXPECT_EQ(walker.camera(), "side");
  EXPECT_EQ(walker.size(), 84);
  EXPECT_EQ(walker.frame_bytes(), 21168u);
  EXPECT_EQ(walker.episode_length(), 500);
  EXPECT_EQ(walker.action_repeat(), 2);
  EXPECT_THROW(walker.frame(), std::logic_error);
  walker.reset(1);
  EXPECT_EQ(walker.frame().size(), 21168u);
  EXPECT_EQ(walker.stack().size(), 3u * 21168u);
  EXPECT_EQ(walker.state().size(), walker.task().spec().obs_dim);
  PixelTask quadruped("quadruped-walk");
  EXPECT_EQ(quadruped.camera(), "y");
  EXPECT_EQ(quadruped.episode_length(), 500);
}

TEST(PixelTask, FramesAreChannelMajorRendererImages) {
  PixelTask pixels("cheetah-run");
  pixels.reset(4);
  pixels.step(Eigen::VectorXd::Constant(pixels.action_dim(), 0.3));
  RenderOptions options;
  options.width = options.height = kSide;
  options.camera = "side";
  Renderer renderer(pixels.task(), options);
  const Image image = renderer.render(pixels.task().save_state());
  const auto& f = pixels.frame();
  for (int y = 0; y < kSide; ++y)
    for (int x = 0; x < kSide; ++x)
      for (int c = 0; c < 3; ++c)
        ASSERT_EQ(f[c * kPlane + y * kSide + x], image.at(x, y, c)) << "x " << x << " y " << y << " c " << c;
}

TEST(PixelTask, FramesAreTopDown) {
  for (const std::string name : {"walker-walk", "cheetah-run", "quadruped-walk"}) {
    PixelTask pixels(name);
    const auto actions = random_actions(10, pixels.action_dim(), 2);
    for (uint64_t seed : {1, 2}) {
      pixels.reset(seed);
      expect_upright(name, pixels.frame(), "at reset, seed " + std::to_string(seed));
      for (const auto& a : actions) pixels.step(a);
      expect_upright(name, pixels.frame(), "after 10 steps, seed " + std::to_string(seed));
    }
    // The checks can tell: a bottom-up frame fails them.
    const auto upside_down = flipped(pixels.frame());
    if (name.rfind("quadruped-", 0) == 0) {
      EXPECT_GT(band_mean(upside_down, 0, 6), 2.0);
    } else {
      const RowStats s = row_stats(upside_down);
      EXPECT_GT(s.body_mean_row + 5, s.floor_mean_row) << name;
    }
  }
}

TEST(PixelTask, ActionRepeatSumsRewardsAndStopsAtTheEpisodeEnd) {
  PixelOptions options;
  options.size = 8;  // the physics is what matters here
  options.action_repeat = 3;
  PixelTask pixels("walker-walk", options);
  auto reference = make_task("walker-walk");
  const auto actions = random_actions(64, pixels.action_dim(), 9);
  pixels.reset(7);
  reference->reset(7);
  EXPECT_EQ(pixels.episode_length(), 334);  // ceil(1000 / 3)
  int agent_steps = 0, control_steps = 0;
  PixelStep last;
  while (!pixels.episode_over()) {
    const auto& a = actions[agent_steps % actions.size()];
    last = pixels.step(a);
    ++agent_steps;
    double sum = 0;
    int taken = 0;
    for (int k = 0; k < 3 && !reference->episode_over(); ++k, ++taken) sum += reference->step(a).reward;
    control_steps += taken;
    ASSERT_EQ(last.control_steps, taken);
    ASSERT_EQ(last.reward, sum) << "agent step " << agent_steps;
    ASSERT_EQ(last.agent_step, agent_steps);
    ASSERT_EQ(pixels.state(), reference->observation());
  }
  EXPECT_EQ(agent_steps, 334);
  EXPECT_EQ(control_steps, 1000);
  EXPECT_EQ(last.control_steps, 1);
  EXPECT_TRUE(last.time_limit);
  EXPECT_TRUE(last.done());
  EXPECT_THROW(pixels.step(actions[0]), std::logic_error);
  // The default: 2 control steps per agent step, 500 agent steps per episode.
  PixelOptions two;
  two.size = 8;
  PixelTask cheetah("cheetah-run", two);
  cheetah.reset(1);
  int steps = 0;
  while (!cheetah.step(actions[steps % actions.size()].head(cheetah.action_dim())).done()) ++steps;
  EXPECT_EQ(steps + 1, 500);
}

TEST(PixelTask, StackIsOldestFirstWithTheResetFrameRepeated) {
  PixelTask pixels("walker-walk");
  pixels.reset(3);
  const auto actions = random_actions(4, pixels.action_dim(), 1);
  std::vector<std::vector<std::uint8_t>> frames{pixels.frame()};
  auto expect_stack = [&](std::vector<int> which, const std::string& when) {
    const auto& s = pixels.stack();
    for (int k = 0; k < 3; ++k)
      EXPECT_TRUE(std::equal(frames[which[k]].begin(), frames[which[k]].end(), s.begin() + k * 21168))
          << when << ": slot " << k << " should be frame " << which[k];
  };
  expect_stack({0, 0, 0}, "reset");
  for (int t = 1; t <= 4; ++t) {
    pixels.step(actions[t - 1]);
    frames.push_back(pixels.frame());
  }
  EXPECT_NE(frames[0], frames[1]) << "the walker should move in one agent step";
  // Replay the same episode to look at the stack after each step.
  pixels.reset(3);
  pixels.step(actions[0]);
  expect_stack({0, 0, 1}, "step 1");
  pixels.step(actions[1]);
  expect_stack({0, 1, 2}, "step 2");
  pixels.step(actions[2]);
  expect_stack({1, 2, 3}, "step 3");
  pixels.step(actions[3]);
  expect_stack({2, 3, 4}, "step 4");
}

TEST(PixelTask, SameSeedGivesByteIdenticalFrames) {
  PixelTask a("quadruped-walk"), b("quadruped-walk");
  const auto actions = random_actions(8, a.action_dim(), 4);
  a.reset(11);
  b.reset(11);
  EXPECT_EQ(a.frame(), b.frame());
  for (const auto& act : actions) {
    EXPECT_EQ(a.step(act).reward, b.step(act).reward);
    ASSERT_EQ(a.frame(), b.frame());
    ASSERT_EQ(a.stack(), b.stack());
  }
  b.reset(12);
  a.reset(11);
  EXPECT_NE(a.frame(), b.frame()) << "another seed, another start";
}

TEST(PixelTask, SaveRestoreResumesExactly) {
  PixelTask pixels("quadruped-walk");
  const auto actions = random_actions(8, pixels.action_dim(), 6);
  pixels.reset(5);
  for (int t = 0; t < 4; ++t) pixels.step(actions[t]);
  const PixelState saved = pixels.save_state();
  std::vector<std::vector<std::uint8_t>> stacks;
  std::vector<double> rewards;
  for (int t = 4; t < 8; ++t) {
    rewards.push_back(pixels.step(actions[t]).reward);
    stacks.push_back(pixels.stack());
  }
  // Restore into a fresh object (a resumed run).
  PixelTask resumed("quadruped-walk");
  resumed.restore_state(saved);
  EXPECT_EQ(resumed.agent_step(), 4);
  EXPECT_EQ(resumed.stack(), saved.stack);
  for (int t = 4; t < 8; ++t) {
    EXPECT_EQ(resumed.step(actions[t]).reward, rewards[t - 4]);
    ASSERT_EQ(resumed.stack(), stacks[t - 4]) << "agent step " << t + 1;
  }
  // Mismatches are errors that leave the task as it was.
  PixelState bad = saved;
  bad.stack.pop_back();
  EXPECT_THROW(resumed.restore_state(bad), std::invalid_argument);
  PixelTask walker("walker-walk");
  walker.reset(1);
  const auto before = walker.stack();
  EXPECT_THROW(walker.restore_state(saved), std::invalid_argument);
  EXPECT_EQ(walker.stack(), before);
}

TEST(PixelTask, BadOptionsAreErrors) {
  PixelOptions o;
  o.action_repeat = 0;
  EXPECT_THROW(PixelTask("walker-walk", o), std::invalid_argument);
  o = PixelOptions();
  o.frame_stack = 0;
  EXPECT_THROW(PixelTask("walker-walk", o), std::invalid_argument);
  o = PixelOptions();
  o.camera = "nope";
  try {
    PixelTask p("walker-walk", o);
    FAIL() << "no exception for a missing camera";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("side"), std::string::npos) << e.what();
  }
  EXPECT_THROW(PixelTask(std::unique_ptr<Task>(), PixelOptions()), std::invalid_argument);
  PixelTask p("walker-walk");
  EXPECT_THROW(p.step(Eigen::VectorXd::Zero(6)), std::logic_error);
  p.reset(1);
  EXPECT_THROW(p.step(Eigen::VectorXd::Zero(5)), std::invalid_argument);
  EXPECT_EQ(p.agent_step(), 0);
}

}  // namespace
}  // namespace surf
