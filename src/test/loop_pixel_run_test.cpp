// observation = pixels in the experiment loop (docs/pixels.md): a small DrQ-v2 run from rendered walker frames
// completes and writes eval.csv / train.csv with the state runs' columns; a run interrupted after a checkpoint
// and resumed ends byte-identical (agent, frame replay, rendered task state, CSV rows) to the uninterrupted
// one; the preference methods are refused with pixels; a states configuration does not change.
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

#include <yaml-cpp/yaml.h>

namespace surf {
namespace {
using test::quiet;
using test::read_bytes;
using test::rows_without_times;

std::string fresh_folder(const std::string& name) { return test::fresh_folder("surf_pixel_run_test_", name); }

namespace fs = std::filesystem;

// 32x32 frames and a tiny DrQ-v2, so that a run past the first 500-step episode (updates need a complete
// one) fits a test: 700 agent steps, updates from step 100, an evaluation at step 500.
ExperimentConfig tiny_pixel_config(int64_t checkpoint_every) {
  return load_experiment_config(
      SURF_CONFIG_DEFAULT, "smoke",
      {"method=sac", "observation=pixels", "precision=fp32", "task=walker-walk", "steps=700",
       "schedule.seed_steps=100", "schedule.eval_every=500", "schedule.eval_episodes=1",
       "schedule.checkpoint_every=" + std::to_string(checkpoint_every), "pixels.size=32", "pixels.filters=8",
       "pixels.feature_dim=8", "pixels.hidden=32", "pixels.batch=16", "pixels.shift_pad=2",
       "pixels.replay_capacity=2000"});
}

TEST(PixelRunTest, SmallRunCompletesAndWritesTheStateRunsColumns) {
  const ExperimentConfig config = tiny_pixel_config(0);
  ASSERT_TRUE(config.pixels_run());
  const std::string folder = fresh_folder("smoke");
  {
    Experiment experiment(config);
    EXPECT_TRUE(experiment.pixels());
    EXPECT_THROW(experiment.agent(), std::logic_error);
    RunRecorder recorder(experiment, quiet(folder));
    experiment.run(&recorder);
    recorder.checkpoint();
    EXPECT_EQ(experiment.step_count(), 700);
    EXPECT_GT(experiment.pixel_agent().updates(), 0);  // updates ran (every 2nd step from 500 to 700)
    EXPECT_LE(experiment.pixel_agent().updates(), 100);
  }
  const auto eval = rows_without_times(folder + "/eval.csv");
  ASSERT_EQ(eval.size(), 2u);
  EXPECT_EQ(eval[0], "step,mean_return,std_return,success_rate,total_feedback,labelled_feedback");
  EXPECT_EQ(eval[1].substr(0, 4), "500,");
  const auto train = rows_without_times(folder + "/train.csv");
  ASSERT_EQ(train.size(), 2u);  // one finished 500-step episode
  EXPECT_EQ(train[0], "episode,step,true_return,model_return,success,diverged,critic_loss,alpha");
  for (const char* name : {"agent.ckpt", "replay.ckpt", "pixel.ckpt", "experiment.ckpt"})
    EXPECT_TRUE(fs::exists(folder + "/checkpoint/" + name)) << name;
  fs::remove_all(folder);
}

TEST(PixelRunTest, ResumedRunIsByteIdenticalToTheUninterruptedOne) {
  const ExperimentConfig config = tiny_pixel_config(300);  // checkpoints at 300 and 600
  const std::string whole = fresh_folder("whole"), resumed = fresh_folder("resumed");
  // Stopped at 650, past the checkpoint at 600: those 50 steps are lost and redone.
  test::run_whole_and_resumed(config, whole, resumed, 650,
                              [](const Experiment& experiment) { ASSERT_EQ(experiment.step_count(), 600); });
  // Everything but experiment.ckpt (it holds the wall time).
  test::expect_same_run(whole, resumed, {"agent.ckpt", "replay.ckpt", "replay.ckpt.frames0", "pixel.ckpt"},
                        {"eval.csv", "train.csv"});
  fs::remove_all(whole);
  fs::remove_all(resumed);
}

TEST(PixelRunTest, PpeIsRefusedWithPixelsAndQpaLoads) {
  try {
    load_experiment_config(SURF_CONFIG_DEFAULT, "smoke", {"method=ppe", "observation=pixels", "schedule.unsup_steps=0"});
    ADD_FAILURE() << "ppe with pixels was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("no pixel version"), std::string::npos) << e.what();
  }
  // The SURF combinations (surf_qpa, ...) have no pixel version either.
  EXPECT_THROW(load_experiment_config(SURF_CONFIG_DEFAULT, "smoke",
                                      {"method=surf_qpa", "observation=pixels", "schedule.unsup_steps=0"}),
               std::invalid_argument);
  // qpa: QPA's options on PEBBLE-pixel (loop_pixel_qpa_test runs it).
  EXPECT_NO_THROW(load_experiment_config(SURF_CONFIG_DEFAULT, "smoke",
                                         {"method=qpa", "observation=pixels", "schedule.unsup_steps=0"}));
  // surf: like pebble, its pre-training steps are refused and 0 is accepted (loop_pixel_surf_test runs it).
  EXPECT_THROW(load_experiment_config(SURF_CONFIG_DEFAULT, "smoke", {"method=surf", "observation=pixels"}),
               std::invalid_argument);
  EXPECT_NO_THROW(load_experiment_config(SURF_CONFIG_DEFAULT, "smoke",
                                         {"method=surf", "observation=pixels", "schedule.unsup_steps=0"}));
  // pebble: the smoke preset's pre-training steps are refused (pixel PEBBLE has none), 0 is accepted.
  EXPECT_THROW(load_experiment_config(SURF_CONFIG_DEFAULT, "smoke", {"method=pebble", "observation=pixels"}),
               std::invalid_argument);
  EXPECT_NO_THROW(load_experiment_config(SURF_CONFIG_DEFAULT, "smoke",
                                         {"method=pebble", "observation=pixels", "schedule.unsup_steps=0"}));
  EXPECT_THROW(load_experiment_config(SURF_CONFIG_DEFAULT, "smoke", {"method=sac", "observation=video"}),
               std::invalid_argument);
  EXPECT_THROW(load_experiment_config(SURF_CONFIG_DEFAULT, "smoke", {"method=sac", "pixels.sizes=32"}),
               std::invalid_argument);
}

TEST(PixelRunTest, PixelSettingsComeFromTheObservationAndTaskSections) {
  const ExperimentConfig walker =
      load_experiment_config(SURF_CONFIG_DEFAULT, "paper", {"method=sac", "observation=pixels"});
  EXPECT_EQ(walker.steps, 500000);  // agent steps = 1M frames
  EXPECT_EQ(walker.schedule.seed_steps, 2000);
  EXPECT_EQ(walker.schedule.eval_every, 5000);
  EXPECT_EQ(walker.schedule.unsup_steps, 0);
  EXPECT_EQ(walker.pixels.batch, 512);
  EXPECT_EQ(walker.pixels.n_step, 1);
  EXPECT_EQ(walker.pixels.std_duration, 100000);
  const ExperimentConfig cheetah = load_experiment_config(SURF_CONFIG_DEFAULT, "paper",
                                                          {"method=sac", "observation=pixels", "task=cheetah-run"});
  EXPECT_EQ(cheetah.steps, 500000);  // the state section's 1M environment steps do not apply
  EXPECT_EQ(cheetah.pixels.batch, 256);
  EXPECT_EQ(cheetah.pixels.n_step, 3);
  EXPECT_EQ(cheetah.pixels.std_duration, 500000);
  // A resolved pixel configuration reads back as itself.
  EXPECT_EQ(parse_resolved_config_text(walker.to_yaml(), "test").to_yaml(), walker.to_yaml());
}

// observations.pixels.methods may hold only the methods a pixel run has: a block for another one (a typo, or a
// method pixels do not support) is an error naming it, not a block silently never applied.
TEST(PixelRunTest, UnknownMethodUnderThePixelSectionIsRefusedByName) {
  YAML::Node file = YAML::LoadFile(SURF_CONFIG_DEFAULT);
  ASSERT_TRUE(file["observations"]["pixels"]["methods"].IsMap());
  file["observations"]["pixels"]["methods"]["ppe"]["reward"]["ensemble"] = 1;
  const std::string folder = fresh_folder("unknown_method");
  fs::create_directories(folder);
  const std::string path = folder + "/experiment.yaml";
  {
    YAML::Emitter out;
    out << file;
    std::ofstream(path) << out.c_str();
  }
  // The same file without the extra block loads (the refusal is the block's, not the copy's).
  EXPECT_NO_THROW(load_experiment_config(SURF_CONFIG_DEFAULT, "smoke", {"method=sac", "observation=pixels"}));
  try {
    load_experiment_config(path, "smoke", {"method=sac", "observation=pixels"});
    FAIL() << "observations.pixels.methods.ppe was accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("observations.pixels.methods.ppe is not one of: sac, pebble, surf, qpa"),
              std::string::npos)
        << e.what();
  }
  // A states run does not read the pixel section's methods.
  EXPECT_NO_THROW(load_experiment_config(path, "smoke", {"method=surf"}));
}

TEST(PixelRunTest, StatesConfigurationIsUnchanged) {
  const ExperimentConfig states = load_experiment_config(SURF_CONFIG_DEFAULT, "paper", {"method=surf"});
  EXPECT_EQ(states.observation, "states");
  EXPECT_FALSE(states.pixels_run());
  EXPECT_EQ(states.steps, 500000);
  EXPECT_EQ(states.schedule.seed_steps, 1000);
  EXPECT_EQ(states.schedule.unsup_steps, 9000);
  EXPECT_EQ(states.schedule.eval_every, 10000);
  // A resolved configuration written before pixel runs existed (no observation, no pixels) reads as states.
  std::string text = states.to_yaml();
  text = text.substr(0, text.find("observation:"));
  const ExperimentConfig legacy = parse_resolved_config_text(text, "legacy");
  EXPECT_EQ(legacy.observation, "states");
  EXPECT_EQ(legacy.to_yaml(), states.to_yaml());
  Experiment experiment(load_experiment_config(SURF_CONFIG_DEFAULT, "smoke", {"method=sac", "precision=fp32"}));
  EXPECT_FALSE(experiment.pixels());
  EXPECT_THROW(experiment.pixel_agent(), std::logic_error);
}

}  // namespace
}  // namespace surf
