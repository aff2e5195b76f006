// QPA from pixels (method qpa with observation pixels; docs/pixels.md "QPA from pixels"): the preset's options on
// PEBBLE-pixel, the refusals, the hybrid replay from the first session until the budget is spent, crops and
// hybrid replay changing the run (and, both off, method qpa being PEBBLE-pixel byte for byte), and a resume
// byte-identical to the uninterrupted run.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "run_test_util.h"
#include "surf/loop/experiment.h"
#include "surf/loop/run_recorder.h"

namespace surf {
namespace {
namespace fs = std::filesystem;
using test::expect_same_run;
using test::quiet;
using test::read_bytes;
using test::run_whole_and_resumed;

std::string fresh_folder(const std::string& name) { return test::fresh_folder("surf_pixel_qpa_test_", name); }

// loop_pixel_pebble_test's tiny run (32x32 frames; sessions at steps 500 and 600) with `method`.
ExperimentConfig tiny(const std::string& method, std::vector<std::string> extra = {}, int64_t checkpoint_every = 0) {
  extra.insert(extra.begin(), "reward.pebble_epochs=3");
  return load_experiment_config(SURF_CONFIG_DEFAULT, "smoke",
                                test::tiny_pixel_preference_overrides(method, 700, checkpoint_every, extra));
}

void run_into(const ExperimentConfig& config, const std::string& folder) {
  Experiment experiment(config);
  RunRecorder recorder(experiment, quiet(folder));
  experiment.run(&recorder);
  recorder.checkpoint();
}

TEST(PixelQpaTest, ThePresetPutsQpasOptionsOnPebblePixel) {
  const ExperimentConfig c = tiny("qpa");
  EXPECT_EQ(c.feedback.pool, 10);
  EXPECT_EQ(c.feedback.sampler, "uniform");
  EXPECT_EQ(c.reward.ensemble, 1);
  EXPECT_TRUE(c.qpa.augmentation);
  EXPECT_EQ(c.qpa.crops, 20);
  EXPECT_FALSE(c.qpa.schedule) << "PEBBLE-pixel's passes stand in for QPA's schedule";
  EXPECT_TRUE(c.qpa.hybrid_replay);
  EXPECT_DOUBLE_EQ(c.qpa.omega, 0.5);
  EXPECT_FALSE(c.ppe.morse);
  EXPECT_DOUBLE_EQ(c.reward.lr, 1e-4) << "the pixel reward settings, not the state ones";
}

TEST(PixelQpaTest, StateOnlyOptionsAreRefusedWithTheReason) {
  auto refused = [](const std::string& method, const std::vector<std::string>& extra, const std::string& says) {
    try {
      tiny(method, extra);
      ADD_FAILURE() << method << " with " << (extra.empty() ? "" : extra[0]) << " was accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
    }
  };
  refused("ppe", {}, "PPE's Morse net");
  refused("qpa", {"qpa.schedule=true"}, "qpa.schedule=false");
  refused("surf", {"qpa.augmentation=true", "surf.tda=false"}, "qpa.augmentation applies to a PEBBLE-pixel base");
  refused("qpa", {"rune.bonus=true", "reward.ensemble=2"}, "rune.bonus");
  EXPECT_NO_THROW(tiny("surf", {"qpa.hybrid_replay=true"})) << "the hybrid replay composes with pixel SURF";
}

TEST(PixelQpaTest, HybridReplayRunsFromTheFirstSessionUntilTheBudgetIsSpent) {
  const std::string folder = fresh_folder("hybrid");
  Experiment experiment(tiny("qpa"));
  RunRecorder recorder(experiment, quiet(folder));
  std::vector<int64_t> due;
  while (!experiment.finished()) {
    experiment.step(&recorder);
    if (experiment.pixel_hybrid_replay_due()) due.push_back(experiment.step_count());
  }
  // The first session at step 500 (then the critic reset's 100 uniform updates), the budget spent at 600.
  ASSERT_FALSE(due.empty());
  EXPECT_EQ(due.front(), 501);
  EXPECT_EQ(due.back(), 600);
  EXPECT_EQ(due.size(), 100u);
  EXPECT_EQ(experiment.total_feedback(), 20);
  EXPECT_EQ(experiment.pixel_rounds(), 2);
  fs::remove_all(folder);
}

TEST(PixelQpaTest, CropsAndHybridReplayChangeTheRunAndBothOffItIsPebblePixel) {
  const std::string qpa = fresh_folder("qpa"), off = fresh_folder("off"), pebble = fresh_folder("pebble");
  run_into(tiny("qpa"), qpa);
  run_into(tiny("qpa", {"qpa.augmentation=false", "qpa.hybrid_replay=false"}), off);
  run_into(tiny("pebble", {"feedback.pool=10", "reward.ensemble=1"}), pebble);
  for (const char* file : {"agent.ckpt", "reward.ckpt", "replay.ckpt", "pixel.ckpt"})
    EXPECT_TRUE(read_bytes(off + "/checkpoint/" + file) == read_bytes(pebble + "/checkpoint/" + file)) << file;
  EXPECT_FALSE(read_bytes(qpa + "/checkpoint/reward.ckpt") == read_bytes(pebble + "/checkpoint/reward.ckpt"));
  EXPECT_FALSE(read_bytes(qpa + "/checkpoint/agent.ckpt") == read_bytes(pebble + "/checkpoint/agent.ckpt"));
  // Crops alone change the reward model.
  const std::string crops = fresh_folder("crops");
  run_into(tiny("qpa", {"qpa.hybrid_replay=false"}), crops);
  EXPECT_FALSE(read_bytes(crops + "/checkpoint/reward.ckpt") == read_bytes(pebble + "/checkpoint/reward.ckpt"));
  for (const auto& f : {qpa, off, pebble, crops}) fs::remove_all(f);
}

TEST(PixelQpaTest, ResumedRunIsByteIdenticalToTheUninterruptedOne) {
  const ExperimentConfig config = tiny("qpa", {}, 300);  // checkpoints at 300 and 600 (while hybrid is on)
  const std::string whole = fresh_folder("whole"), resumed = fresh_folder("resumed");
  run_whole_and_resumed(config, whole, resumed, 650, [](const Experiment& experiment) {
    ASSERT_EQ(experiment.step_count(), 600);
    EXPECT_EQ(experiment.total_feedback(), 10);
    EXPECT_TRUE(experiment.pixel_hybrid_replay_due());
  });
  expect_same_run(whole, resumed, {"agent.ckpt", "replay.ckpt", "replay.ckpt.frames0", "pixel.ckpt", "reward.ckpt"});
  fs::remove_all(whole);
  fs::remove_all(resumed);
}

}  // namespace
}  // namespace surf
