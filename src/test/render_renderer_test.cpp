// Offscreen rendering of the quadruped from saved states: real pictures, different poses give different
// pictures, the running task is left alone, PNG files round-trip, bad input is a clear error. Prints the
// frame rate (no timing assertion).
#include "surf/render/renderer.h"

#include <gtest/gtest.h>

#include <unistd.h>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>

#include "surf/common/rng.h"
#include "surf/render/image.h"
#include "surf/tasks/task.h"
#include "fake_task.h"

namespace surf {
namespace {

double mean_abs_difference(const Image& a, const Image& b) {
  EXPECT_EQ(a.rgb.size(), b.rgb.size());
  double sum = 0;
  for (size_t i = 0; i < a.rgb.size(); ++i) sum += std::abs(int(a.rgb[i]) - int(b.rgb[i]));
  return sum / static_cast<double>(a.rgb.size());
}

double variance(const Image& image) {
  double sum = 0, sum2 = 0;
  for (uint8_t v : image.rgb) {
    sum += v;
    sum2 += double(v) * v;
  }
  const double n = static_cast<double>(image.rgb.size());
  return sum2 / n - (sum / n) * (sum / n);
}

size_t distinct_colours(const Image& image) {
  std::set<uint32_t> colours;
  for (size_t i = 0; i < image.rgb.size(); i += 3)
    colours.insert(uint32_t(image.rgb[i]) << 16 | uint32_t(image.rgb[i + 1]) << 8 | image.rgb[i + 2]);
  return colours.size();
}

std::string temp_path(const std::string& name) {
  return "/tmp/surf_render_test_" + std::to_string(getpid()) + "_" + name;
}

class RenderQuadruped : public ::testing::Test {
 protected:
  void SetUp() override {
    task_ = make_task("quadruped-walk");
    task_->reset(1);
  }
  std::unique_ptr<Task> task_;
};

TEST_F(RenderQuadruped, FrameIsARealPicture) {
  Renderer renderer(*task_);
  EXPECT_EQ(renderer.width(), 256);
  EXPECT_EQ(renderer.height(), 256);
  EXPECT_EQ(renderer.camera(), "side");
  const Image image = renderer.render(task_->save_state());
  ASSERT_EQ(image.width, 256);
  ASSERT_EQ(image.height, 256);
  ASSERT_EQ(image.rgb.size(), 256u * 256u * 3u);
  EXPECT_GT(variance(image), 100.0) << "a blank or nearly uniform frame";
  EXPECT_GT(distinct_colours(image), 50u);
}

TEST_F(RenderQuadruped, DifferentPosesGiveDifferentPictures) {
  Renderer renderer(*task_);
  const SimState first = task_->save_state();
  task_->reset(2);  // another random orientation
  const SimState second = task_->save_state();
  const Image a = renderer.render(first);
  const Image b = renderer.render(second);
  const Image a_again = renderer.render(first);
  EXPECT_GT(mean_abs_difference(a, b), 1.0);
  EXPECT_EQ(a.rgb, a_again.rgb) << "rendering is deterministic";
}

TEST_F(RenderQuadruped, CameraTracksTheTorso) {
  Renderer renderer(*task_);
  SimState here = task_->save_state();
  // Upright, legs at 0, in the air: the torso fills the middle of the frame wherever the body is.
  here.qpos[2] = 1.0;
  here.qpos[3] = 1;
  here.qpos[4] = here.qpos[5] = here.qpos[6] = 0;
  SimState there = here;
  there.qpos[0] += 3.0;
  there.qpos[1] -= 2.0;
  const Image a = renderer.render(here);
  const Image b = renderer.render(there);
  double centre_difference = 0;
  for (int y = 118; y < 138; ++y)
    for (int x = 118; x < 138; ++x)
      for (int c = 0; c < 3; ++c) centre_difference += std::abs(int(a.at(x, y, c)) - int(b.at(x, y, c)));
  EXPECT_LT(centre_difference / (20 * 20 * 3), 2.0) << "the body moved in the frame";
  EXPECT_GT(mean_abs_difference(a, b), 0.1) << "the floor should have moved under the body";
}

TEST_F(RenderQuadruped, RenderingLeavesTheTaskAlone) {
  Rng rng(3);
  Eigen::VectorXd action(12);
  for (int t = 0; t < 5; ++t) {
    for (int i = 0; i < 12; ++i) action[i] = rng.uniform(-1, 1);
    task_->step(action);
  }
  const SimState old_state = task_->save_state();
  for (int t = 0; t < 5; ++t) task_->step(action);
  const Eigen::VectorXd obs_before = task_->observation();
  const SimState state_before = task_->save_state();
  Renderer renderer(*task_);
  renderer.render(old_state);
  EXPECT_EQ(task_->observation(), obs_before);
  const SimState state_after = task_->save_state();
  EXPECT_EQ(state_after.qpos, state_before.qpos);
  EXPECT_EQ(state_after.qvel, state_before.qvel);
  EXPECT_EQ(state_after.sensordata, state_before.sensordata);
  EXPECT_FALSE(task_->step(action).diverged);
}

TEST_F(RenderQuadruped, SizeIsConfigurableAndSequencesRender) {
  RenderOptions options;
  options.width = 160;
  options.height = 96;
  Renderer renderer(*task_, options);
  std::vector<SimState> states;
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(12);
  for (int t = 0; t < 4; ++t) {
    states.push_back(task_->save_state());
    for (int k = 0; k < 10; ++k) task_->step(zero);
  }
  const std::vector<Image> frames = renderer.render(states);
  ASSERT_EQ(frames.size(), 4u);
  for (const Image& f : frames) {
    EXPECT_EQ(f.width, 160);
    EXPECT_EQ(f.height, 96);
    EXPECT_GT(variance(f), 100.0);
  }
  EXPECT_GT(mean_abs_difference(frames.front(), frames.back()), 0.1) << "the quadruped falls and settles";
}

TEST_F(RenderQuadruped, PngRoundTripAndStrip) {
  Renderer renderer(*task_);
  const Image frame = renderer.render(task_->save_state());
  const std::string path = temp_path("frame.png");
  write_png(path, frame);
  const Image back = read_png(path);
  EXPECT_EQ(back.width, 256);
  EXPECT_EQ(back.height, 256);
  EXPECT_EQ(back.rgb, frame.rgb);
  std::remove(path.c_str());

  std::vector<Image> frames(5, frame);
  frames[4] = Image(256, 256);  // black
  const Image strip = tile_images(frames, 3);
  EXPECT_EQ(strip.width, 3 * 256);
  EXPECT_EQ(strip.height, 2 * 256);
  EXPECT_EQ(strip.at(256 + 10, 20, 1), frame.at(10, 20, 1));    // cell 1
  EXPECT_EQ(strip.at(10, 256 + 128, 0), frame.at(10, 128, 0));  // cell 3, second row
  EXPECT_EQ(strip.at(256 + 128, 256 + 128, 2), 0);              // cell 4: the black frame
  EXPECT_EQ(strip.at(512 + 128, 256 + 128, 2), 0);              // unused cell
  const std::string strip_path = temp_path("strip.png");
  write_png(strip_path, strip);
  EXPECT_EQ(read_png(strip_path).rgb, strip.rgb);
  std::remove(strip_path.c_str());
}

// Every registered task has a `side` camera that shows it.
TEST(RenderAllTasks, EveryTaskRendersFromItsSideCamera) {
  for (const std::string& name : task_names()) {
    std::unique_ptr<Task> task = make_task(name);
    task->reset(1);
    RenderOptions options;
    options.width = options.height = 128;
    Renderer renderer(*task, options);
    const Image first = renderer.render(task->save_state());
    for (int t = 0; t < 25; ++t) task->step(Eigen::VectorXd::Constant(task->spec().action_dim, 0.5));
    const Image later = renderer.render(task->save_state());
    EXPECT_GT(variance(first), 100.0) << name;
    EXPECT_GT(distinct_colours(first), 30u) << name;
    EXPECT_GT(mean_abs_difference(first, later), 0.05) << name << ": half a second of motion did not show";
  }
}

// A task that is not a MuJoCo task (the renderer needs a model).
class NotMujoco : public EmptyTask {
 public:
  NotMujoco() : EmptyTask("not-mujoco") {}
};

TEST_F(RenderQuadruped, BadInputIsAClearError) {
  RenderOptions bad_camera;
  bad_camera.camera = "nope";
  try {
    Renderer renderer(*task_, bad_camera);
    FAIL() << "no exception for a missing camera";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("side"), std::string::npos)
        << "should list the cameras: " << e.what();
  }
  RenderOptions zero;
  zero.width = 0;
  EXPECT_THROW(Renderer(*task_, zero), std::invalid_argument);
  const NotMujoco not_mujoco;
  EXPECT_THROW(Renderer renderer(not_mujoco), std::invalid_argument);

  Renderer renderer(*task_);
  SimState s = task_->save_state();
  SimState other = s;
  other.task = "walker-walk";
  EXPECT_THROW(renderer.render(other), std::invalid_argument);
  SimState short_qpos = s;
  short_qpos.qpos.pop_back();
  EXPECT_THROW(renderer.render(short_qpos), std::invalid_argument);
  SimState nan = s;
  nan.qpos[4] = std::nan("");
  EXPECT_THROW(renderer.render(nan), std::invalid_argument);
  EXPECT_NO_THROW(renderer.render(s)) << "still usable after rejected input";

  EXPECT_THROW(read_png(temp_path("missing.png")), std::runtime_error);
  EXPECT_THROW(write_png("/nonexistent-dir/x.png", Image(2, 2)), std::runtime_error);
  EXPECT_THROW(write_png(temp_path("empty.png"), Image()), std::invalid_argument);
  EXPECT_THROW(tile_images({Image(2, 2), Image(3, 2)}, 2), std::invalid_argument);
  EXPECT_THROW(Renderer::from_model_file("/nonexistent/model.xml"), std::runtime_error);
}

TEST_F(RenderQuadruped, TwoRenderersTakeTurnsOnOneThread) {
  RenderOptions small;
  small.width = small.height = 64;
  Renderer big(*task_);
  Renderer little(*task_, small);
  const SimState s = task_->save_state();
  const Image a = big.render(s);
  const Image b = little.render(s);
  const Image a_again = big.render(s);
  EXPECT_EQ(b.width, 64);
  EXPECT_EQ(a.rgb, a_again.rgb);
}

TEST_F(RenderQuadruped, RenderersOnTwoThreadsAtOnce) {
  const SimState s = task_->save_state();
  const Image expected = Renderer(*task_).render(s);
  // Made one after the other on this thread, then each used (and destroyed) on its own thread.
  auto left = std::make_unique<Renderer>(*task_);
  auto right = std::make_unique<Renderer>(*task_);
  std::vector<Image> left_frames, right_frames;
  auto work = [&s](std::unique_ptr<Renderer> renderer, std::vector<Image>* out) {
    for (int i = 0; i < 20; ++i) out->push_back(renderer->render(s));
  };
  std::thread a(work, std::move(left), &left_frames);
  std::thread b(work, std::move(right), &right_frames);
  a.join();
  b.join();
  ASSERT_EQ(left_frames.size(), 20u);
  ASSERT_EQ(right_frames.size(), 20u);
  for (int i = 0; i < 20; ++i) {
    EXPECT_EQ(left_frames[i].rgb, expected.rgb) << i;
    EXPECT_EQ(right_frames[i].rgb, expected.rgb) << i;
  }
}

// Frames per second for a 20 s episode's worth of states (every 4th control step), fast and full look.
TEST_F(RenderQuadruped, MeasureFrameRate) {
  std::vector<SimState> states;
  Rng rng(8);
  Eigen::VectorXd action(12);
  for (int t = 0; t < 1000; ++t) {
    for (int i = 0; i < 12; ++i) action[i] = rng.uniform(-1, 1);
    task_->step(action);
    if (t % 4 == 0) states.push_back(task_->save_state());
  }
  struct Setting {
    int width, height;
    bool fast;
    size_t frames;  // the slow settings time fewer frames
  };
  const Setting settings[] = {{256, 256, true, states.size()},
                              {84, 84, true, states.size()},
                              {640, 480, true, states.size() / 4},
                              {256, 256, false, states.size() / 10}};
  for (const Setting& setting : settings) {
    RenderOptions options;
    options.width = setting.width;
    options.height = setting.height;
    options.fast = setting.fast;
    const auto made = std::chrono::steady_clock::now();
    Renderer renderer(*task_, options);
    renderer.render(states.front());  // warm up (shader compilation, texture upload)
    const double setup = std::chrono::duration<double>(std::chrono::steady_clock::now() - made).count();
    const std::vector<SimState> timed(states.begin(), states.begin() + setting.frames);
    const auto start = std::chrono::steady_clock::now();
    const std::vector<Image> frames = renderer.render(timed);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf(
        "[ fps      ] quadruped-walk %dx%d %s look: %zu frames in %.3f s = %.1f frames/s (set-up and "
        "first frame %.0f ms)\n",
        setting.width, setting.height, setting.fast ? "fast" : "full", frames.size(), seconds,
        frames.size() / seconds, 1000 * setup);
    EXPECT_EQ(frames.size(), timed.size());
  }
}

}  // namespace
}  // namespace surf
