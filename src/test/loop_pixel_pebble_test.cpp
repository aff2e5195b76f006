// PEBBLE from pixels in the experiment loop (docs/pixels.md): a small run asks its feedback rounds on schedule,
// stores the reward model's r̂ (not the true reward), relabels, resets the critic once; a run resumed from a
// checkpoint between its rounds ends byte-identical to the uninterrupted one (agent, frame replay, reward model,
// labelled pairs, CSV rows).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "surf/loop/experiment.h"
#include "surf/loop/run_recorder.h"
#include "run_test_util.h"
#include "surf/rl/drqv2.h"

namespace surf {
namespace {
using test::quiet;
using test::read_bytes;
using test::expect_same_run;
using test::rows_without_times;
using test::run_whole_and_resumed;

std::string fresh_folder(const std::string& name) { return test::fresh_folder("surf_pixel_pebble_test_", name); }

namespace fs = std::filesystem;

// 32x32 frames, tiny networks; the first round at step 500 (the first episode has ended), the second at 600.
ExperimentConfig tiny_pebble_config(int64_t checkpoint_every) {
  return load_experiment_config(SURF_CONFIG_DEFAULT, "smoke",
                                test::tiny_pixel_preference_overrides(
                                    "pebble", 700, checkpoint_every, {"reward.pebble_epochs=3", "reward.ensemble=2"}));
}

TEST(PixelPebbleTest, RoundsOnScheduleAndTheAgentLearnsFromTheModelReward) {
  const std::string folder = fresh_folder("smoke");
  {
    Experiment experiment(tiny_pebble_config(0));
    RunRecorder recorder(experiment, quiet(folder));
    experiment.run(&recorder);
    EXPECT_EQ(experiment.total_feedback(), 20);
    // 100 updates after the critic reset at step 500, then one at each even step 502 .. 698.
    EXPECT_EQ(experiment.pixel_agent().updates(), 100 + 99);
  }
  const auto feedback = rows_without_times(folder + "/feedback.csv");
  ASSERT_EQ(feedback.size(), 3u);
  EXPECT_EQ(feedback[1].substr(0, 16), "0,500,10,10,10,1");
  EXPECT_EQ(feedback[2].substr(0, 16), "1,600,10,10,20,2");
  const auto train = rows_without_times(folder + "/train.csv");
  ASSERT_EQ(train.size(), 2u);
  std::vector<std::string> fields;
  std::stringstream row(train[1]);
  for (std::string f; std::getline(row, f, ',');) fields.push_back(f);
  EXPECT_NE(fields[2], fields[3]) << "the stored reward is the model's, not the true one: " << train[1];
  fs::remove_all(folder);
}

TEST(PixelPebbleTest, ResumedRunIsByteIdenticalToTheUninterruptedOne) {
  const ExperimentConfig config = tiny_pebble_config(300);  // checkpoints at 300 and 600 (before round 2)
  const std::string whole = fresh_folder("whole"), resumed = fresh_folder("resumed");
  run_whole_and_resumed(config, whole, resumed, 650, [](const Experiment& experiment) {
    ASSERT_EQ(experiment.step_count(), 600);
    EXPECT_EQ(experiment.total_feedback(), 10);
  });
  expect_same_run(whole, resumed, {"agent.ckpt", "replay.ckpt", "replay.ckpt.frames0", "pixel.ckpt", "reward.ckpt"});
  fs::remove_all(whole);
  fs::remove_all(resumed);
}

}  // namespace
}  // namespace surf
