// PixelQueryStates, the states agent_node keeps for a pixel run's GUI clips (docs/pixels.md, "Human and outside
// teachers"): which episodes it keeps, how a resumed run's repeated steps and an episode begun before a resume are
// handled, the exact round trip of its file, damaged files refused without touching the log, and
// Experiment::set_checkpoint_extra putting such a file into a checkpoint whose load then checks it.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "surf/loop/experiment.h"
#include "surf/loop/pixel_query_states.h"
#include "sim_state_test_util.h"
#include "test/corruption_mutations.h"

namespace surf {
namespace {
namespace fs = std::filesystem;

std::string temp_path(const std::string& name) {
  return (fs::temp_directory_path() / ("surf_pixel_query_states_" + name)).string();
}

// A state whose every field says which episode and step it is.
SimState state_of(uint64_t episode, int step) {
  SimState s;
  s.task = "walker-walk";
  const double v = 1000.0 * static_cast<double>(episode) + step;
  s.time = 0.01 * step;
  s.qpos = {v, v + 0.5, -v};
  s.qvel = {v * 0.25, 3.0};
  s.act = {-0.5 * v};
  s.ctrl = {0.1 * step};
  s.qfrc_applied = {0.0, v * 0.125};
  s.xfrc_applied = {v, 0.0, 0.0, 0.0, 0.0, -v};
  s.userdata = {7.0};
  s.qacc_warmstart = {v - 1.0};
  s.mocap_pos = {1.0, 2.0, v};
  s.mocap_quat = {1.0, 0.0, 0.0, 0.0};
  s.sensordata = {v * 2.0};
  s.episode_step = step;
  s.episode_over = step == 9;
  return s;
}

void record(PixelQueryStates& log, uint64_t episode, int first, int last) {
  for (int t = first; t <= last; ++t) {
    const float obs[2] = {static_cast<float>(episode), static_cast<float>(t)};
    log.record(episode, t, obs, 2, state_of(episode, t));
  }
}

void expect_episode(const PixelQueryStates& log, uint64_t episode, int steps) {
  const PixelQueryStates::Episode* e = log.covering(episode, 0, steps);
  ASSERT_NE(e, nullptr) << "episode " << episode;
  ASSERT_EQ(e->states.size(), static_cast<size_t>(steps));
  ASSERT_EQ(e->obs.size(), static_cast<size_t>(2 * steps));
  for (int t = 0; t < steps; ++t) {
    test::expect_same_sim_state(e->states[static_cast<size_t>(t)], state_of(episode, t),
                                "episode " + std::to_string(episode) + " step " + std::to_string(t));
    EXPECT_EQ(e->obs[static_cast<size_t>(2 * t + 1)], static_cast<float>(t));
  }
}

TEST(PixelQueryStates, KeepsTheLatestEpisodesAndAnswersOnlyWholeSegments) {
  PixelQueryStates log(2);
  record(log, 0, 0, 9);
  record(log, 1, 0, 9);
  record(log, 2, 0, 4);  // the open episode
  EXPECT_EQ(log.episodes(), 2u);
  EXPECT_EQ(log.covering(0, 0, 1), nullptr) << "the oldest episode beyond the 2 kept";
  expect_episode(log, 1, 10);
  EXPECT_NE(log.covering(2, 2, 3), nullptr);
  EXPECT_EQ(log.covering(2, 2, 4), nullptr) << "step 5 of the open episode is not recorded yet";
  EXPECT_EQ(log.covering(1, -1, 2), nullptr);
  EXPECT_EQ(log.covering(7, 0, 1), nullptr);
}

TEST(PixelQueryStates, RepeatedStepsRestartAnEpisodeAndAnEpisodeBegunElsewhereHasNone) {
  PixelQueryStates log(3);
  record(log, 0, 0, 9);
  record(log, 1, 0, 6);
  record(log, 1, 3, 9);  // a resumed run repeating steps 3.. of episode 1: its log starts again and has none
  EXPECT_EQ(log.covering(1, 3, 1), nullptr);
  EXPECT_EQ(log.episodes(), 1u) << "an episode without states takes no place among the kept ones";
  record(log, 1, 0, 9);
  expect_episode(log, 1, 10);
  PixelQueryStates fresh(3);
  record(fresh, 4, 5, 9);  // begun before a resume that brought no log back
  EXPECT_EQ(fresh.episodes(), 0u);
  record(fresh, 5, 0, 3);
  EXPECT_NE(fresh.covering(5, 0, 4), nullptr);
}

TEST(PixelQueryStates, TheSavedLogComesBackExactlyAndContinues) {
  PixelQueryStates log(3);
  record(log, 0, 0, 9);
  record(log, 1, 0, 9);
  record(log, 2, 0, 4);
  const std::string path = temp_path("roundtrip.ckpt");
  log.save(path);
  PixelQueryStates back(3);
  back.load(path);
  EXPECT_EQ(back.episodes(), 3u);
  expect_episode(back, 0, 10);
  expect_episode(back, 1, 10);
  expect_episode(back, 2, 5);
  record(back, 2, 5, 9);  // the resumed run's next step follows the saved ones
  expect_episode(back, 2, 10);
  const std::string again = temp_path("roundtrip2.ckpt");
  back.save(again);
  record(log, 2, 5, 9);
  log.save(path);
  EXPECT_EQ(test::read_file_bytes(path), test::read_file_bytes(again)) << "saving the continued logs differs";
  PixelQueryStates other(4);
  try {
    other.load(path);
    FAIL() << "a log saved for 3 kept episodes loaded into one that keeps 4";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  fs::remove(path);
  fs::remove(again);
}

TEST(PixelQueryStates, DamagedFilesAreRefusedByNameAndLeaveTheLog) {
  PixelQueryStates written(2);
  record(written, 3, 0, 9);
  record(written, 4, 0, 6);
  const std::string path = temp_path("intact.ckpt"), damaged = temp_path("damaged.ckpt");
  written.save(path);
  const std::string intact = test::read_file_bytes(path);
  PixelQueryStates target(2);
  record(target, 8, 0, 2);
  Rng rng(11);
  for (int k = 0; k < 100; ++k) {
    const test::Mutation m = test::random_mutation(intact.size(), rng);
    test::write_file_bytes(damaged, test::apply_mutation(intact, m));
    std::string error;
    try {
      target.load(damaged);
    } catch (const std::exception& e) {
      error = e.what();
    }
    ASSERT_FALSE(error.empty()) << m.describe() << " loaded without an error";
    EXPECT_NE(error.find(damaged), std::string::npos) << m.describe() << ": " << error;
    ASSERT_EQ(target.episodes(), 1u) << m.describe();
    ASSERT_NE(target.covering(8, 0, 3), nullptr) << m.describe();
  }
  fs::remove(path);
  fs::remove(damaged);
}

TEST(PixelQueryStates, ACheckpointExtraIsSavedInsideTheCheckpointAndChecked) {
  const ExperimentConfig config = load_experiment_config(
      SURF_CONFIG_DEFAULT, "smoke", {"method=sac", "precision=fp32", "steps=200", "schedule.checkpoint_every=0",
                                     "schedule.seed_steps=100"});
  const std::string folder = temp_path("experiment");
  fs::remove_all(folder);
  PixelQueryStates log(2);
  record(log, 0, 0, 9);
  {
    Experiment run(config);
    run.set_checkpoint_extra([&](const std::string& checkpoint) {
      EXPECT_NE(checkpoint, folder) << "written into the folder being saved, before the swap";
      log.save(checkpoint + "/extra.ckpt");
    });
    run.run();
    run.save_checkpoint(folder);
  }
  ASSERT_TRUE(fs::exists(folder + "/extra.ckpt"));
  PixelQueryStates back(2);
  back.load(folder + "/extra.ckpt");
  expect_episode(back, 0, 10);
  {
    Experiment resumed(config);
    EXPECT_NO_THROW(resumed.load_checkpoint(folder));
  }
  std::ofstream(folder + "/extra.ckpt", std::ios::app) << "x";  // another size than the manifest lists
  Experiment resumed(config);
  try {
    resumed.load_checkpoint(folder);
    FAIL() << "a checkpoint whose extra file changed size loaded";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("extra.ckpt"), std::string::npos) << e.what();
  }
  fs::remove_all(folder);
}

}  // namespace
}  // namespace surf
