// An in-process run's data log (surf_run --record-data) exported and trained from: a seeded SURF smoke run with
// the log (and states) on, `export_dataset --run DIR` of its folder (no bag), read back with read_dataset_h5:
// the run's transitions, its 20 queries with their origins, the scripted teacher's labels and the model
// versions; the states restore the run's steps; train_offline from the file (and from --run) writes a model;
// damaged logs are errors naming the file.
#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>
#include <string>

#include "dataset_h5.h"
#include "run_data_folder.h"
#include "surf/common/fnv1a.h"
#include "surf/loop/experiment.h"
#include "surf/loop/run_data_log.h"
#include "surf/loop/run_recorder.h"
#include "surf/tasks/task.h"
#include "surf_reward/message_conversion.h"
#include "surf_sim/sim_state_conversion.h"
#include "train_offline_fixture.h"

namespace surf_reward::test {
namespace {

namespace fs = std::filesystem;

class RunDataFolder : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = scratch_folder("run_data_folder");
    run_ = dir_ + "/run";
    config_ = surf::load_experiment_config(SURF_CONFIG_DEFAULT, "smoke", {"method=surf", "precision=fp32"});
    {
      static std::ostringstream quiet;
      surf::Experiment experiment(config_);
      surf::RunRecorderOptions o;
      o.folder = run_;
      o.progress_every_s = 0;
      o.progress = &quiet;
      o.record_data = true;
      o.record_states = true;
      surf::RunRecorder recorder(experiment, o);
      experiment.run(&recorder);
      recorder.checkpoint();
    }
    h5_ = dir_ + "/run.h5";
    export_status_ = run(std::string(EXPORT_DATASET_BIN) + " --run " + run_ + " --out " + h5_ + " --states --quiet",
                         export_output_, dir_ + "/export.log");
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  static std::string dir_, run_, h5_, export_output_;
  static int export_status_;
  static surf::ExperimentConfig config_;
};
std::string RunDataFolder::dir_, RunDataFolder::run_, RunDataFolder::h5_, RunDataFolder::export_output_;
int RunDataFolder::export_status_ = -1;
surf::ExperimentConfig RunDataFolder::config_;

TEST_F(RunDataFolder, TheExportHoldsTheRunsStepsQueriesLabelsAndModels) {
  ASSERT_EQ(export_status_, 0) << export_output_;
  EXPECT_NE(export_output_.find("exported 1 data log(s), 1 run(s): 3 episodes (3000 steps; 0 incomplete dropped), "
                                "20 queries, 20 labels, 3 reward-model versions"),
            std::string::npos)
      << export_output_;
  const surf::RunDataLog log = surf::read_run_data_log(run_ + "/data/run.log", false);
  const RecordedRuns runs = read_dataset_h5(h5_);
  ASSERT_EQ(runs.runs.size(), 1u);
  const RecordedRun& r = runs.runs[0];
  EXPECT_EQ(r.config_text, file_text(run_ + "/data/config.yaml"));
  EXPECT_EQ(r.run_folder, run_);
  ASSERT_EQ(r.steps.size(), log.transitions.size());
  for (const auto& t : log.transitions) {
    const StepRecord& s = r.steps.at(uint64_t(t.step));
    ASSERT_TRUE(s.obs == t.obs && s.action == t.action && s.true_reward == t.true_reward &&
                s.model_reward == t.model_reward && int(s.episode) == t.episode)
        << "step " << t.step;
  }
  ASSERT_EQ(r.queries.size(), 20u);
  for (const auto& q : log.queries) {
    const surf_msgs::SegmentPairQuery& m = r.queries.at(q.id).query;
    EXPECT_EQ(m.feedback_round, q.round);
    EXPECT_EQ(int64_t(m.first.episode), q.origin.episode_first);
    EXPECT_EQ(int64_t(m.first.start_step), q.origin.start_first);
    EXPECT_EQ(int64_t(m.second.episode), q.origin.episode_second);
    EXPECT_EQ(int64_t(m.second.start_step), q.origin.start_second);
    EXPECT_EQ(m.first.steps, 60u);
    EXPECT_EQ(m.label_window_start, 5u);
    EXPECT_EQ(m.label_window_steps, 50u);
  }
  ASSERT_EQ(r.labels.size(), 20u);
  for (const auto& a : log.answers) {
    const surf_msgs::PreferenceLabel& l = r.labels.at(a.id).label;
    EXPECT_EQ(l.choice, to_choice(a.choice)) << "query " << a.id;
    EXPECT_EQ(l.teacher_kind, surf_msgs::PreferenceLabel::TEACHER_SCRIPTED);
    EXPECT_EQ(l.teacher_id, config_.feedback.teacher);
    EXPECT_EQ(l.answered_stamp.toSec(), 0.0);  // the log keeps no times
  }
  ASSERT_EQ(r.reward_models.size(), 3u);
  const std::string model = file_text(run_ + "/checkpoint/reward.ckpt");
  EXPECT_EQ(r.reward_models.at(2).fnv1a, surf::fnv1a(model.data(), model.size()));
  EXPECT_EQ(r.reward_models.at(2).step, 2000u);
}

// The states the log kept restore the run: state before step t + its action = its next observation, exactly.
TEST_F(RunDataFolder, TheExportedStatesReplayTheSteps) {
  ASSERT_EQ(export_status_, 0) << export_output_;
  const RecordedRuns runs = read_dataset_h5(h5_);
  const auto task = surf::make_task(config_.task);
  for (uint64_t step : {0ull, 1234ull, 2999ull}) {
    const StepRecord& s = runs.runs.at(0).steps.at(step);
    ASSERT_FALSE(s.state.qpos.empty()) << "step " << step;
    task->restore_state(surf_sim::from_msg(s.state));
    const Eigen::VectorXd action = Eigen::Map<const Eigen::VectorXf>(s.action.data(), long(s.action.size())).cast<double>();
    const Eigen::VectorXf next = task->step(action).observation.cast<float>();
    EXPECT_TRUE(std::vector<float>(next.data(), next.data() + next.size()) == s.next_obs) << "step " << step;
  }
}

TEST_F(RunDataFolder, TrainOfflineTrainsFromTheExportAndFromTheFolder) {
  ASSERT_EQ(export_status_, 0) << export_output_;
  const std::string common = " --method surf --folds 0 --precision fp32 --quiet";
  std::string text;
  ASSERT_EQ(run(std::string(TRAIN_OFFLINE_BIN) + " --dataset " + h5_ + " --out " + dir_ + "/from_h5" + common, text,
                dir_ + "/t1.log"),
            0)
      << text;
  ASSERT_EQ(run(std::string(TRAIN_OFFLINE_BIN) + " --run " + run_ + " --out " + dir_ + "/from_run" + common, text,
                dir_ + "/t2.log"),
            0)
      << text;
  const std::string a = file_text(dir_ + "/from_h5/checkpoint/reward.ckpt");
  EXPECT_FALSE(a.empty());
  EXPECT_TRUE(a == file_text(dir_ + "/from_run/checkpoint/reward.ckpt"));
}

TEST_F(RunDataFolder, DamagedOrMissingLogsAreNamedErrors) {
  const std::string torn = dir_ + "/torn";
  fs::create_directories(torn + "/data");
  for (const char* name : {"config.yaml", "run.log"})
    fs::copy_file(run_ + "/data/" + name, torn + "/data/" + name);
  fs::resize_file(torn + "/data/run.log", fs::file_size(torn + "/data/run.log") - 3);
  std::string text;
  const std::string tool = EXPORT_DATASET_BIN;
  EXPECT_EQ(run(tool + " --run " + torn + " --out " + dir_ + "/torn.h5 --quiet", text, dir_ + "/e1.log"), 1);
  EXPECT_NE(text.find(torn + "/data/run.log"), std::string::npos) << text;
  EXPECT_NE(text.find("torn last record"), std::string::npos) << text;
  EXPECT_FALSE(fs::exists(dir_ + "/torn.h5"));

  const std::string empty = scratch_folder("no_bag_no_log");
  EXPECT_EQ(run(tool + " --run " + empty + " --out " + dir_ + "/none.h5", text, dir_ + "/e2.log"), 1);
  EXPECT_NE(text.find("no run.bag and no data/run.log"), std::string::npos) << text;
  EXPECT_NE(text.find("--record-data"), std::string::npos) << text;
}

}  // namespace
}  // namespace surf_reward::test
