// The in-process run's data log (RunRecorderOptions::record_data, surf/loop/run_data_log.h): a seeded fp32 SURF
// smoke run writes every transition, its 20 queries and answers and the reward-model versions; the log changes
// nothing in the run; a resumed run's log is byte-identical to the uninterrupted one's; damaged logs and
// unsupported runs are named errors.
#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <fstream>
#include <string>
#include <vector>

#include "run_test_util.h"
#include "surf/common/fnv1a.h"
#include "surf/loop/experiment.h"
#include "surf/loop/run_data_log.h"
#include "surf/loop/run_recorder.h"

namespace surf {
namespace {
namespace fs = std::filesystem;
using test::quiet;
using test::read_bytes;

ExperimentConfig smoke(int64_t checkpoint_every = 0) {
  return load_experiment_config(SURF_CONFIG_DEFAULT, "smoke",
                                {"method=surf", "precision=fp32",
                                 "schedule.checkpoint_every=" + std::to_string(checkpoint_every)});
}

RunRecorderOptions logging(const std::string& folder, bool resume = false) {
  RunRecorderOptions o = quiet(folder, resume);
  o.record_data = !resume;  // a resume takes it from the checkpoint
  return o;
}

void run(const ExperimentConfig& config, const RunRecorderOptions& options) {
  Experiment experiment(config);
  RunRecorder recorder(experiment, options);
  experiment.run(&recorder);
  recorder.checkpoint();
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

// One logged and one plain run of the same seed, shared by the tests below.
class DataLog : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    logged_ = test::fresh_folder("surf_data_log_test_", "logged");
    plain_ = test::fresh_folder("surf_data_log_test_", "plain");
    run(smoke(), logging(logged_));
    run(smoke(), quiet(plain_));
    // And without any observer: no hook is set, nothing is reported.
    Experiment experiment(smoke());
    experiment.run();
    experiment.save_checkpoint(plain_ + "/bare");
  }
  static void TearDownTestSuite() {
    fs::remove_all(logged_);
    fs::remove_all(plain_);
  }
  static std::string log_path() { return logged_ + "/data/run.log"; }
  static std::string logged_, plain_;
};
std::string DataLog::logged_, DataLog::plain_;

TEST_F(DataLog, HoldsEveryTransitionQueryAnswerAndModelVersion) {
  const ExperimentConfig config = smoke();
  const RunDataLog log = read_run_data_log(log_path());
  EXPECT_EQ(log.obs_dim, 24);
  EXPECT_EQ(log.action_dim, 6);
  EXPECT_FALSE(log.states);
  ASSERT_EQ(int64_t(log.transitions.size()), config.steps);
  int episodes = 0;
  for (size_t i = 0; i < log.transitions.size(); ++i) {
    const LoggedTransition& t = log.transitions[i];
    ASSERT_EQ(t.step, int64_t(i));
    EXPECT_EQ(t.episode_step, int(i % 1000));
    EXPECT_EQ(t.episode, int(i / 1000));
    EXPECT_EQ(t.done, t.episode_step == 999);
    if (!t.done) {
      EXPECT_EQ(t.next_obs, log.transitions[i + 1].obs) << "step " << i;
    }
    episodes += t.done ? 1 : 0;
  }
  EXPECT_EQ(episodes, 3);

  ASSERT_EQ(log.queries.size(), 20u);
  ASSERT_EQ(log.answers.size(), 20u);
  for (size_t i = 0; i < 20; ++i) {
    const LoggedQuery& q = log.queries[i];
    EXPECT_EQ(q.id, i + 1);
    EXPECT_EQ(q.round, i / 10);
    EXPECT_EQ(q.step, i < 10 ? 1000 : 2000);  // the smoke schedule's rounds
    EXPECT_EQ(q.length, 60u);                 // SURF: 50 judged + 2 x 5
    EXPECT_EQ(q.label_window_start, 5u);
    EXPECT_EQ(q.label_window_steps, 50u);
    // Segments of complete episodes before the round, inside them.
    EXPECT_LT(q.origin.episode_first, q.step / 1000);
    EXPECT_LT(q.origin.episode_second, q.step / 1000);
    EXPECT_LE(q.origin.start_first + q.length, 1000);
    EXPECT_EQ(log.answers[i].id, q.id);
    EXPECT_EQ(log.answers[i].round, q.round);
    EXPECT_EQ(log.answers[i].teacher, config.feedback.teacher);
  }
  ASSERT_EQ(log.models.size(), 3u);
  for (uint32_t v = 0; v < 3; ++v) {
    EXPECT_EQ(log.models[v].version, v);
    EXPECT_EQ(log.models[v].round, v == 0 ? 0u : v - 1);
    EXPECT_EQ(log.models[v].step, v * 1000);
  }
  EXPECT_NE(log.models[0].fnv1a, log.models[1].fnv1a);
  // The last version is the model the run ended with, byte for byte.
  const std::string final_model = read_bytes(logged_ + "/checkpoint/reward.ckpt");
  EXPECT_EQ(log.models[2].bytes, final_model.size());
  EXPECT_EQ(log.models[2].fnv1a, fnv1a(final_model.data(), final_model.size()));
  // The configuration as a bag's /surf/config: the run's, with commit and folder.
  const std::string text = read_bytes(logged_ + "/data/config.yaml");
  EXPECT_EQ(text, "commit: unknown\nrun_folder: " + logged_ + "\n" + config.to_yaml());
}

// The same checkpoint files as a run without the log, and as one without any observer (the hook draws nothing).
TEST_F(DataLog, ChangesNothingInTheRun) {
  for (const std::string& other : {plain_ + "/checkpoint", plain_ + "/bare"})
    for (const auto& entry : fs::directory_iterator(other)) {
      const std::string name = entry.path().filename().string();
      if (name == "experiment.ckpt") continue;  // wall time and the recorder's note
      EXPECT_TRUE(read_bytes(entry.path().string()) == read_bytes(logged_ + "/checkpoint/" + name))
          << name << " differs from " << other;
    }
  EXPECT_EQ(read_bytes(plain_ + "/config.yaml"), read_bytes(logged_ + "/config.yaml"));
  for (const char* csv : {"eval.csv", "train.csv"})
    EXPECT_EQ(test::rows_without_times(plain_ + "/" + csv), test::rows_without_times(logged_ + "/" + csv)) << csv;
  EXPECT_FALSE(fs::exists(plain_ + "/data"));
}

TEST_F(DataLog, TornOrDamagedLogsAreNamedErrors) {
  const std::string bytes = read_bytes(log_path());
  const std::string copy = test::fresh_folder("surf_data_log_test_", "damaged.log");
  auto write = [&](const std::string& b) { std::ofstream(copy, std::ios::binary) << b; };

  write(bytes.substr(0, bytes.size() - 5));  // a crash in the middle of the last record
  std::string e = error_of([&] { read_run_data_log(copy); });
  EXPECT_NE(e.find(copy), std::string::npos) << e;
  EXPECT_NE(e.find("torn last record"), std::string::npos) << e;

  std::string flipped = bytes;
  flipped[bytes.size() / 2] ^= 0x21;
  write(flipped);
  e = error_of([&] { read_run_data_log(copy); });
  EXPECT_NE(e.find(copy), std::string::npos) << e;
  EXPECT_NE(e.find("checksum mismatch"), std::string::npos) << e;

  write("SURFDLOG" + std::string(16, '\0'));
  e = error_of([&] { read_run_data_log(copy); });
  EXPECT_NE(e.find("version 0"), std::string::npos) << e;
  write("not a log at all, but long enough");
  e = error_of([&] { read_run_data_log(copy); });
  EXPECT_NE(e.find("not a surf-ros run data log"), std::string::npos) << e;
  fs::remove(copy);
}

// Killed after the second round (past the checkpoint at 1500): the resumed log equals the uninterrupted one.
TEST(DataLogResume, ResumedLogIsTheUninterruptedOne) {
  const ExperimentConfig config = smoke(1500);
  const std::string whole = test::fresh_folder("surf_data_log_test_", "whole");
  const std::string resumed = test::fresh_folder("surf_data_log_test_", "resumed");
  run(config, logging(whole));
  {
    Experiment experiment(config);
    RunRecorder recorder(experiment, logging(resumed));
    while (experiment.step_count() < 2300) experiment.step(&recorder);
  }
  Experiment experiment(config);
  experiment.load_checkpoint(resumed + "/checkpoint");
  RunRecorder recorder(experiment, logging(resumed, /*resume=*/true));
  experiment.run(&recorder);
  recorder.checkpoint();
  EXPECT_TRUE(read_bytes(whole + "/data/run.log") == read_bytes(resumed + "/data/run.log"));
  EXPECT_EQ(read_run_data_log(resumed + "/data/run.log").queries.size(), 20u);
  fs::remove_all(whole);
  fs::remove_all(resumed);
}

TEST(DataLogResume, ARunWithoutALogCannotGainOne) {
  const ExperimentConfig config = smoke(300);
  const std::string folder = test::fresh_folder("surf_data_log_test_", "nolog");
  {
    Experiment experiment(config);
    RunRecorder recorder(experiment, quiet(folder));
    while (experiment.step_count() < 300) experiment.step(&recorder);
  }
  Experiment experiment(config);
  experiment.load_checkpoint(folder + "/checkpoint");
  RunRecorderOptions o = quiet(folder, true);
  o.record_data = true;
  const std::string e = error_of([&] { RunRecorder recorder(experiment, o); });
  EXPECT_NE(e.find("began without one"), std::string::npos) << e;
  fs::remove_all(folder);
}

TEST(DataLogRefusals, PixelRunsAreRefusedBeforeAnythingIsWritten) {
  const ExperimentConfig config = load_experiment_config(
      SURF_CONFIG_DEFAULT, "smoke", test::tiny_pixel_preference_overrides("surf", 600, 0));
  Experiment experiment(config);
  const std::string folder = test::fresh_folder("surf_data_log_test_", "pixels");
  const std::string e = error_of([&] { RunRecorder recorder(experiment, logging(folder)); });
  EXPECT_NE(e.find("pixel runs cannot record a data log"), std::string::npos) << e;
  EXPECT_FALSE(fs::exists(folder));
  fs::remove_all(folder);
}

}  // namespace
}  // namespace surf
