// Resuming an in-process run from its checkpoint: a run interrupted after checkpoint step K (and some steps
// beyond it, which are lost) and continued from the checkpoint ends byte-identical to the uninterrupted run
// (agent, reward model, replay buffer, stores) with the same CSV rows; bad checkpoints give named errors.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "surf/loop/experiment.h"
#include "surf/loop/run_recorder.h"
#include "run_test_util.h"

namespace surf {
namespace {
using test::quiet;
using test::read_bytes;
using test::rows_without_times;

std::string fresh_folder(const std::string& name) { return test::fresh_folder("surf_resume_test_", name); }

namespace fs = std::filesystem;

ExperimentConfig smoke_config(const std::string& method, int64_t checkpoint_every,
                              std::vector<std::string> extra = {}) {
  std::vector<std::string> overrides = {"method=" + method, "precision=fp32",
                                        "schedule.checkpoint_every=" + std::to_string(checkpoint_every)};
  overrides.insert(overrides.end(), extra.begin(), extra.end());
  return load_experiment_config(SURF_CONFIG_DEFAULT, "smoke", overrides);
}

// A RunRecorder that also keeps the evaluation means as computed (the CSV has 6 digits).
struct EvalMeans : RunRecorder {
  using RunRecorder::RunRecorder;
  std::vector<double> means;
  void on_evaluation(const EvaluationSummary& e) override {
    means.push_back(e.mean_return);
    RunRecorder::on_evaluation(e);
  }
};

std::vector<double> run_whole(const ExperimentConfig& config, const std::string& folder) {
  Experiment experiment(config);
  EvalMeans recorder(experiment, quiet(folder));
  experiment.run(&recorder);
  recorder.checkpoint();
  return recorder.means;
}

// Runs to `kill_step` (past the checkpoint at config.schedule.checkpoint_every) and drops the experiment,
// as a killed process would; then continues from the checkpoint to the end.
std::vector<double> run_interrupted(const ExperimentConfig& config, const std::string& folder,
                                    int64_t kill_step) {
  {
    Experiment experiment(config);
    RunRecorder recorder(experiment, quiet(folder));
    while (experiment.step_count() < kill_step) experiment.step(&recorder);
  }
  Experiment experiment(config);
  experiment.load_checkpoint(folder + "/checkpoint");
  EXPECT_EQ(experiment.step_count(), config.schedule.checkpoint_every);
  EvalMeans recorder(experiment, quiet(folder, /*resume=*/true));
  experiment.run(&recorder);
  recorder.checkpoint();
  return recorder.means;
}

void expect_identical_runs(const std::string& whole, const std::string& resumed) {
  for (const auto& entry : fs::directory_iterator(whole + "/checkpoint")) {
    const std::string name = entry.path().filename().string();
    if (name == "experiment.ckpt") continue;  // holds the wall time
    EXPECT_TRUE(read_bytes(entry.path().string()) == read_bytes(resumed + "/checkpoint/" + name))
        << name << " differs after the resume";
  }
  EXPECT_EQ(rows_without_times(whole + "/eval.csv", 1), rows_without_times(resumed + "/eval.csv", 1));
  EXPECT_EQ(rows_without_times(whole + "/train.csv", 1), rows_without_times(resumed + "/train.csv", 1));
  EXPECT_EQ(rows_without_times(whole + "/feedback.csv", 1), rows_without_times(resumed + "/feedback.csv", 1));
}

struct ResumeCase {
  std::string method;
  int64_t checkpoint, kill;  // smoke: rounds at 1000 and 2000, evaluations at 1000, 2000, 3000
  std::vector<std::string> extra = {};  // other overrides
  std::string tag = "";                 // names the case when `extra` is given
};
void PrintTo(const ResumeCase& c, std::ostream* out) {
  *out << c.method << " checkpoint " << c.checkpoint << " kill " << c.kill;
}

class ResumeTest : public ::testing::TestWithParam<ResumeCase> {};

TEST_P(ResumeTest, ResumedRunEqualsTheUninterruptedOne) {
  const ResumeCase c = GetParam();
  const ExperimentConfig config = smoke_config(c.method, c.checkpoint, c.extra);
  const std::string name = c.method + c.tag;
  const std::string whole = fresh_folder(name + "_whole"), resumed = fresh_folder(name + "_resumed");
  const std::vector<double> all = run_whole(config, whole);
  const std::vector<double> resumed_means = run_interrupted(config, resumed, c.kill);
  expect_identical_runs(whole, resumed);
  // The evaluations after the checkpoint, as the resumed run saw them, are the uninterrupted run's last ones.
  ASSERT_GE(all.size(), resumed_means.size());
  ASSERT_FALSE(resumed_means.empty());
  const std::vector<double> tail(all.end() - static_cast<std::ptrdiff_t>(resumed_means.size()), all.end());
  EXPECT_EQ(tail, resumed_means);
  fs::remove_all(whole);
  fs::remove_all(resumed);
}

INSTANTIATE_TEST_SUITE_P(
    Methods, ResumeTest,
    ::testing::Values(ResumeCase{"sac", 2000, 2400},  // at an episode end: evaluation right after the resume
                      ResumeCase{"pebble", 1500, 1900},  // between the two feedback rounds
                      ResumeCase{"surf", 1500, 2300},    // killed after the second round: it is redone
                      ResumeCase{"pebble", 600, 1100},   // in the state-entropy pre-training
                      ResumeCase{"qpa", 1500, 1900},     // QPA: hybrid replay, one member, crops
                      // RUNE's bonus column in the replay checkpoint
                      ResumeCase{"surf", 1500, 1900, {"rune.bonus=true"}, "_rune"},
                      // PPE: the Morse net and its stream (morse.ckpt), EXT's stream (behaviour.ckpt), MDQ's
                      // second round after the resume
                      ResumeCase{"ppe", 1500, 1900},
                      ResumeCase{"surf", 1500, 2300, {"ppe.morse=true", "ppe.ext=true", "ppe.mdq=true"}, "_ppe"}),
    [](const ::testing::TestParamInfo<ResumeCase>& info) {
      return info.param.method + info.param.tag + "_at_" + std::to_string(info.param.checkpoint);
    });

// A short pebble run with a checkpoint at 300 (pre-training), for the error cases.
std::string folder_with_checkpoint(const std::string& name, const ExperimentConfig& config) {
  const std::string folder = fresh_folder(name);
  Experiment experiment(config);
  RunRecorder recorder(experiment, quiet(folder));
  while (experiment.step_count() < 300) experiment.step(&recorder);
  return folder;
}

std::string load_error(const ExperimentConfig& config, const std::string& folder) {
  Experiment experiment(config);
  try {
    experiment.load_checkpoint(folder);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(Resume, BadCheckpointsAreNamedErrors) {
  const ExperimentConfig config = smoke_config("pebble", 300);
  const std::string folder = folder_with_checkpoint("errors", config);
  const std::string checkpoint = folder + "/checkpoint";
  EXPECT_EQ(load_error(config, checkpoint), "");  // the intact checkpoint loads

  // Another configuration (seed) is refused and the differing key is named.
  const std::string mismatch = load_error(smoke_config("pebble", 300, {"seed=7"}), checkpoint);
  EXPECT_NE(mismatch.find("another configuration"), std::string::npos) << mismatch;
  EXPECT_NE(mismatch.find("seed"), std::string::npos) << mismatch;

  // No checkpoint at all.
  const std::string missing = load_error(config, folder + "/nowhere");
  EXPECT_NE(missing.find("no checkpoint"), std::string::npos) << missing;

  // One flipped byte inside the agent's file: its checksum fails, the file is named.
  {
    std::fstream agent(checkpoint + "/agent.ckpt", std::ios::in | std::ios::out | std::ios::binary);
    agent.seekg(-10, std::ios::end);
    const char byte = static_cast<char>(agent.get());
    agent.seekp(-10, std::ios::end);
    agent.put(static_cast<char>(byte ^ 0x5a));
  }
  const std::string corrupt = load_error(config, checkpoint);
  EXPECT_NE(corrupt.find("agent.ckpt"), std::string::npos) << corrupt;

  // A truncated replay buffer no longer matches the manifest's file list.
  fs::resize_file(checkpoint + "/replay.ckpt", fs::file_size(checkpoint + "/replay.ckpt") / 2);
  const std::string truncated = load_error(config, checkpoint);
  EXPECT_NE(truncated.find("replay.ckpt is missing or not the file experiment.ckpt lists"), std::string::npos)
      << truncated;
  // A missing learner file, likewise.
  fs::remove(checkpoint + "/episodes.ckpt");
  const std::string removed = load_error(config, checkpoint);
  EXPECT_NE(removed.find("episodes.ckpt is missing"), std::string::npos) << removed;
  fs::remove_all(folder);
}

TEST(Resume, AKillBetweenTheRenamesLeavesThePreviousCheckpoint) {
  const ExperimentConfig config = smoke_config("sac", 300);
  const std::string folder = folder_with_checkpoint("renames", config);
  // The state after the first rename of a later save: only checkpoint.old (and a complete .tmp) exist.
  fs::rename(folder + "/checkpoint", folder + "/checkpoint.old");
  EXPECT_EQ(Experiment::checkpoint_location(folder + "/checkpoint"), folder + "/checkpoint.old");
  Experiment experiment(config);
  experiment.load_checkpoint(folder + "/checkpoint");
  EXPECT_EQ(experiment.step_count(), 300);
  // The next save puts the old one back before replacing it, and leaves only the new one.
  for (int i = 0; i < 10; ++i) experiment.step();
  experiment.save_checkpoint(folder + "/checkpoint");
  EXPECT_FALSE(fs::exists(folder + "/checkpoint.old"));
  EXPECT_FALSE(fs::exists(folder + "/checkpoint.tmp"));
  Experiment again(config);
  again.load_checkpoint(folder + "/checkpoint");
  EXPECT_EQ(again.step_count(), 310);
  fs::remove_all(folder);
}

TEST(Resume, RecorderRefusesAFolderWithoutTheCheckpointsRows) {
  const ExperimentConfig config = smoke_config("sac", 300);
  const std::string folder = folder_with_checkpoint("csv", config);
  Experiment experiment(config);
  experiment.load_checkpoint(folder + "/checkpoint");
  fs::resize_file(folder + "/train.csv", 10);  // shorter than at the checkpoint
  try {
    RunRecorder recorder(experiment, quiet(folder, /*resume=*/true));
    FAIL() << "a shortened train.csv was accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("train.csv"), std::string::npos) << e.what();
  }
  fs::remove_all(folder);
}

TEST(Resume, RecorderRefusesCsvFilesOfAnotherVersion) {
  const ExperimentConfig config = smoke_config("sac", 300);
  const std::string folder = folder_with_checkpoint("csv_version", config);
  Experiment experiment(config);
  experiment.load_checkpoint(folder + "/checkpoint");
  // feedback.csv as a version without the model-accuracy columns wrote it (same length, so only the header differs).
  const auto size = fs::file_size(folder + "/feedback.csv");
  {
    std::string old = "round,step,asked,labelled,total_feedback,labelled_feedback,unlabelled_pairs,teacher_agreement,"
                      "reward_steps,reward_epochs,train_accuracy,labelled_loss,unlabelled_loss,confident_fraction,"
                      "seconds\n";
    old.resize(std::max<size_t>(old.size(), size), ' ');
    std::ofstream(folder + "/feedback.csv") << old;
  }
  try {
    RunRecorder recorder(experiment, quiet(folder, /*resume=*/true));
    FAIL() << "a feedback.csv of another version was accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("feedback.csv has other columns"), std::string::npos) << e.what();
  }
  fs::remove_all(folder);
}

// A learner in "another process": it keeps nothing here and saves nothing (as the ROS agent's RemoteLearner).
struct ElsewhereLearner : RewardLearning {
  void add_step(const Eigen::VectorXf&, const Eigen::VectorXf&, float, bool) override {}
  FeedbackRoundStats feedback_round(int, const std::deque<double>&) override { return {}; }
  float predict(const Eigen::VectorXf&, const Eigen::VectorXf&) override { return 0.0f; }
  void relabel(rl::ReplayBuffer&) override {}
  int rounds() const override { return 0; }
  int total_feedback() const override { return 0; }
  int labelled_feedback() const override { return 0; }
  void save(const std::string&) const override {}
};

// Its checkpoint is swapped in as every other (reward_node keeps its own files in <run>/reward_node/, never in the
// agent's checkpoint folder); a learner without load() cannot be resumed.
TEST(Resume, ALearnerElsewhereIsCheckpointedAsAWholeAndCannotResumeWithoutLoad) {
  const ExperimentConfig config = smoke_config("pebble", 0);
  const std::string folder = fresh_folder("elsewhere");
  fs::create_directories(folder);
  std::ofstream(folder + "/stale.ckpt") << "a file of an older save";
  ExperimentParts parts;
  parts.learner = std::make_unique<ElsewhereLearner>();
  Experiment experiment(config, std::move(parts));
  for (int i = 0; i < 250; ++i) experiment.step();
  experiment.save_checkpoint(folder);
  EXPECT_FALSE(fs::exists(folder + "/stale.ckpt"));  // swapped in as a whole
  EXPECT_TRUE(fs::exists(folder + "/agent.ckpt"));
  EXPECT_FALSE(fs::exists(folder + ".tmp"));
  ExperimentParts again;
  again.learner = std::make_unique<ElsewhereLearner>();
  Experiment resumed(config, std::move(again));
  try {
    resumed.load_checkpoint(folder);
    FAIL() << "a learner without load() was resumed";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("cannot be restored"), std::string::npos) << e.what();
  }
  fs::remove_all(folder);
}

}  // namespace
}  // namespace surf
