// The HDF5 dataset (issue 20): a fixture bag of real walker-walk data exported and read back gives the same
// training data and, trained, byte-identical reward models (fp32); the file holds what docs/datasets.md says;
// export_dataset's command line; the Python reader (numpy + h5py, no ROS) builds the same labelled pairs.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <rosbag/bag.h>
#include <surf_msgs/RewardModel.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "bag_dataset.h"
#include "dataset_h5.h"
#include "h5_io.h"
#include "offline_trainer.h"
#include "surf_reward/message_conversion.h"
#include "surf/common/fnv1a.h"
#include "surf/tasks/task.h"
#include "train_offline_fixture.h"

namespace surf_reward::test {
namespace {

namespace fs = std::filesystem;
using surf::teacher::Preference;

class DatasetH5 : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    fixture_ = new Fixture(make_fixture());
    dir_ = scratch_folder("dataset_h5");
    bag_ = dir_ + "/run.bag";
    write_bag(bag_, *fixture_);
    // Two reward-model snapshots, as reward_node publishes them after its rounds.
    rosbag::Bag bag(bag_, rosbag::bagmode::Append);
    for (uint32_t v : {1u, 2u}) {
      surf_msgs::RewardModel m;
      m.header.stamp = ros::Time(200.0 + v);
      m.version = v;
      m.feedback_round = v - 1;
      m.step = 1000 * v;
      m.task = "walker-walk";
      m.format = kRewardModelFormat;
      m.data.assign(100 * v, uint8_t(v));
      bag.write(kRewardModelTopic, m.header.stamp, m);
    }
    bag.close();
    h5_ = dir_ + "/run.h5";
    summary_ = write_dataset_h5(read_recorded_runs({bag_}, read_options()), h5_, {false, false, 2.0});
  }
  static void TearDownTestSuite() {
    delete fixture_;
    fs::remove_all(fs::path(dir_).parent_path());
  }
  static BagDatasetOptions read_options() {
    BagDatasetOptions o;
    o.progress = false;
    o.read_reward_models = true;
    return o;
  }
  template <typename F>
  static std::string error_of(F&& f) {
    try {
      f();
    } catch (const std::exception& e) {
      return e.what();
    }
    return "";
  }
  static Fixture* fixture_;
  static std::string dir_, bag_, h5_;
  static DatasetExportSummary summary_;
};
Fixture* DatasetH5::fixture_ = nullptr;
std::string DatasetH5::dir_, DatasetH5::bag_, DatasetH5::h5_;
DatasetExportSummary DatasetH5::summary_;

TEST_F(DatasetH5, ReadsBackTheBagsTrainingData) {
  EXPECT_EQ(summary_.runs, 1);
  EXPECT_EQ(summary_.episodes, 3);
  EXPECT_EQ(summary_.steps, 3000);
  EXPECT_EQ(summary_.incomplete_episodes, 1);
  EXPECT_EQ(summary_.queries, 200);
  EXPECT_EQ(summary_.labels, 198);
  EXPECT_EQ(summary_.reward_models, 2);

  const BagDataset a = BagDataset::read({bag_}, {false, 2.0});
  const BagDataset b = BagDataset::from_runs(read_dataset_h5(h5_));
  EXPECT_EQ(b.config().to_yaml(), a.config().to_yaml());
  EXPECT_EQ(b.commit(), "fixture");
  EXPECT_EQ(b.pairs().first, a.pairs().first);
  EXPECT_EQ(b.pairs().second, a.pairs().second);
  EXPECT_EQ(b.pairs().reward_first, a.pairs().reward_first);  // query 6's (a human teacher's) from its episode
  EXPECT_EQ(b.pairs().reward_second, a.pairs().reward_second);
  EXPECT_EQ(b.pairs().origins, a.pairs().origins);
  EXPECT_EQ(b.judged_pairs().first, a.judged_pairs().first);
  EXPECT_EQ(b.preferences(), a.preferences());
  EXPECT_EQ(b.query_ids(), a.query_ids());
  EXPECT_EQ(b.label_window_start(), 5);
  EXPECT_EQ(b.label_window_steps(), 50);
  EXPECT_EQ(b.labels_received(), a.labels_received());
  EXPECT_EQ(b.episodes().content_hash(), a.episodes().content_hash());
  EXPECT_EQ(b.counts().skipped, 3);
  EXPECT_EQ(b.counts().duplicate_labels, 1);
  EXPECT_EQ(b.counts().unanswered_queries, 2);
  EXPECT_EQ(b.counts().transitions, 3000);  // the unfinished episode's steps are not exported
  EXPECT_EQ(b.counts().incomplete_episodes, 0);
  EXPECT_NE(b.summary().find("read 1 dataset(s)"), std::string::npos) << b.summary();
}

TEST_F(DatasetH5, TwoRunsInOneFile) {
  // A second run of the same task (other seed, same query ids): episodes are numbered across the file and
  // each query points at its own run's episodes.
  Fixture other = *fixture_;
  other.config.seed += 1;
  other.config_text = "commit: fixture\nrun_folder: /tmp/other-run\n" + other.config.to_yaml();
  for (auto& t : other.transitions)
    for (auto& x : t.obs) x += 1.0f;  // other observations, so a query resolved in the wrong run differs
  for (auto& q : other.queries)
    for (auto* s : {&q.first, &q.second})
      for (auto& x : s->obs) x += 1.0f;
  for (auto& t : other.transitions)
    for (auto& x : t.next_obs) x += 1.0f;
  const std::string bag = dir_ + "/other_run.bag", out = dir_ + "/two_runs.h5";
  write_bag(bag, other);
  const auto s = write_dataset_h5(read_recorded_runs({bag_, bag}, read_options()), out, {false, false, 2.0});
  EXPECT_EQ(s.runs, 2);
  EXPECT_EQ(s.episodes, 6);
  EXPECT_EQ(s.queries, 400);
  const BagDataset a = BagDataset::read({bag_, bag}, {false, 2.0});
  const BagDataset b = BagDataset::from_runs(read_dataset_h5(out));
  EXPECT_EQ(b.counts().runs, 2);
  EXPECT_EQ(b.pairs().size(), 390);
  EXPECT_EQ(b.pairs().first, a.pairs().first);
  EXPECT_EQ(b.pairs().second, a.pairs().second);
  EXPECT_EQ(b.query_ids(), a.query_ids());
  EXPECT_EQ(b.episodes().content_hash(), a.episodes().content_hash());
  EXPECT_EQ(h5::open_file(out).group("queries").read<int64_t>("first_episode", {400})[250],
            3 + fixture_->pairs.origins[50].episode_first);
}

TEST_F(DatasetH5, ReportsWritingProgressWithAnEta) {
  testing::internal::CaptureStderr();
  write_dataset_h5(read_recorded_runs({bag_}, read_options()), dir_ + "/progress.h5", {false, true, 0.0});
  const std::string progress = testing::internal::GetCapturedStderr();
  EXPECT_NE(progress.find("export_dataset: writing episodes: 1000/3000 steps (33%)"), std::string::npos)
      << progress;
  EXPECT_NE(progress.find("ETA"), std::string::npos) << progress;
}

TEST_F(DatasetH5, HoldsWhatTheDocsSay) {
  const h5::Node file = h5::open_file(h5_);
  EXPECT_EQ(file.string_attribute("format"), kDatasetFormat);
  EXPECT_EQ(file.int_attribute("layout_version"), kDatasetLayoutVersion);
  EXPECT_EQ(file.string_attribute("task"), "walker-walk");
  EXPECT_EQ(file.string_attribute("commit"), "fixture");
  EXPECT_EQ(file.string_attribute("config"), fixture_->config_text);
  const h5::Node e1 = file.group("episodes").group("episode_1");
  EXPECT_EQ(e1.int_attribute("first_step"), 1000);
  const auto obs = e1.read<float>("observations", {1001, 24});
  const auto rewards = e1.read<double>("rewards", {1000});
  const auto truncations = e1.read<uint8_t>("truncations", {1000});
  const auto& t = fixture_->transitions;
  EXPECT_EQ(std::vector<float>(obs.begin() + 24 * 7, obs.begin() + 24 * 8), t[1007].obs);
  EXPECT_EQ(std::vector<float>(obs.end() - 24, obs.end()), t[1999].next_obs);
  EXPECT_EQ(rewards[999], t[1999].true_reward);
  EXPECT_EQ(truncations[999], 1);
  EXPECT_EQ(truncations[998], 0);
  EXPECT_EQ(e1.group("infos").read<uint8_t>("time_limit", {1000})[999], 1);
  EXPECT_FALSE(e1.has("states"));

  const h5::Node q = file.group("queries");
  const auto first_episode = q.read<int64_t>("first_episode", {200});
  const auto first_start = q.read<uint32_t>("first_start", {200});
  EXPECT_EQ(first_episode[50], fixture_->pairs.origins[50].episode_first);  // one run: file = run numbering
  EXPECT_EQ(first_start[50], fixture_->pairs.origins[50].start_first);
  EXPECT_EQ(q.read<uint32_t>("length", {200})[0], 60u);
  EXPECT_EQ(q.read<uint32_t>("round", {200})[45], 2u);

  const h5::Node l = file.group("labels");
  const auto label = l.read<int8_t>("label", {198});
  const auto choice = l.read_strings("choice", 198);
  const auto index = l.read<int64_t>("query_index", {198});
  EXPECT_EQ(label[0], dataset_h5::kSkipLabel);
  EXPECT_EQ(choice[0], "skip");
  EXPECT_EQ(label[3], -1);
  EXPECT_EQ(choice[4], "equal");
  for (int i = 5; i < 198; ++i) {
    EXPECT_EQ(index[i], i);
    EXPECT_EQ(label[i], surf::teacher::label_value(fixture_->oracle[i])) << i;
    EXPECT_EQ(choice[i], surf::teacher::to_string(fixture_->oracle[i])) << i;
  }
  EXPECT_EQ(l.read_strings("teacher_id", 198)[9], "oracle");
  EXPECT_EQ(l.read_strings("teacher_kind_name", 198)[9], "scripted");

  const h5::Node m = file.group("reward_models");
  EXPECT_EQ(m.read<uint32_t>("version", {2}), (std::vector<uint32_t>{1, 2}));
  EXPECT_EQ(m.read<uint64_t>("bytes", {2}), (std::vector<uint64_t>{100, 200}));
  const std::vector<uint8_t> two(200, 2);
  EXPECT_EQ(m.read<uint64_t>("fnv1a", {2})[1], surf::fnv1a(two.data(), two.size()));
}

TEST_F(DatasetH5, TrainOfflineFromTheFileWritesTheBagsModel) {
  // SURF with SSL and TDA (its unlabelled pool is cut from the episodes), fp32; few steps and no folds to stay
  // fast (the folds train the same way).
  const std::string common =
      " --method surf --folds 0 --precision fp32 --quiet --set reward.surf_update=5 --set surf.mu=1";
  std::string text;
  ASSERT_EQ(run(std::string(TRAIN_OFFLINE_BIN) + " --bag " + bag_ + " --out " + dir_ + "/from_bag" + common,
                text, dir_ + "/bag.log"),
            0)
      << text;
  ASSERT_EQ(run(std::string(TRAIN_OFFLINE_BIN) + " --dataset " + h5_ + " --out " + dir_ + "/from_h5" + common,
                text, dir_ + "/h5.log"),
            0)
      << text;
  EXPECT_NE(text.find("read 1 dataset(s)"), std::string::npos) << text;
  const std::string a = file_text(dir_ + "/from_bag/checkpoint/reward.ckpt");
  const std::string b = file_text(dir_ + "/from_h5/checkpoint/reward.ckpt");
  ASSERT_GT(a.size(), 1000u);
  EXPECT_TRUE(a == b) << "the reward checkpoints differ";
  EXPECT_EQ(file_text(dir_ + "/from_bag/config.yaml"), file_text(dir_ + "/from_h5/config.yaml"));
  EXPECT_EQ(run(std::string(TRAIN_OFFLINE_BIN) + " --bag " + bag_ + " --dataset " + h5_ + " --out " + dir_ +
                    "/both --method surf",
                text, dir_ + "/both.log"),
            2);
  EXPECT_NE(text.find("not several"), std::string::npos) << text;
}

TEST_F(DatasetH5, SimulatorStatesRoundTrip) {
  Fixture f = *fixture_;
  auto task = surf::make_task("walker-walk");
  task->reset(7);
  const surf::SimState base = task->save_state();
  for (auto& t : f.transitions) {
    if (t.step == 1500) continue;  // one step of episode 1 without a state
    t.state.task = base.task;
    t.state.time = 0.025 * t.episode_step;
    t.state.qpos = base.qpos;
    t.state.qpos[0] = double(t.step);
    t.state.qvel = base.qvel;
    t.state.act = base.act;
    t.state.ctrl = base.ctrl;
    t.state.qacc_warmstart = base.qacc_warmstart;
    t.state.qfrc_applied = base.qfrc_applied;
    t.state.xfrc_applied = base.xfrc_applied;
    t.state.sensordata = base.sensordata;
    t.state.episode_step = t.episode_step;
  }
  const std::string bag = dir_ + "/states.bag", out = dir_ + "/states.h5";
  write_bag(bag, f);
  BagDatasetOptions o = read_options();
  o.keep_states = true;
  DatasetExportOptions w{true, false, 2.0};
  const auto s = write_dataset_h5(read_recorded_runs({bag}, o), out, w);
  EXPECT_EQ(s.episodes_without_states, 1);
  const RecordedRuns back = read_dataset_h5(out);
  const auto& steps = back.runs.at(0).steps;
  EXPECT_EQ(steps.at(2345).state.qpos, f.transitions[2345].state.qpos);
  EXPECT_EQ(steps.at(2345).state.time, f.transitions[2345].state.time);
  EXPECT_EQ(steps.at(2345).state.sensordata, f.transitions[2345].state.sensordata);
  EXPECT_EQ(steps.at(2345).state.episode_step, 345u);
  EXPECT_TRUE(steps.at(1234).state.qpos.empty());  // episode 1 has no states group
  EXPECT_EQ(h5::open_file(out).group("episodes").group("episode_0").group("states").shape("qpos"),
            (std::vector<hsize_t>{1000, base.qpos.size()}));
}

TEST_F(DatasetH5, ExportCommandLine) {
  const std::string tool = EXPORT_DATASET_BIN, log = dir_ + "/cli.log", out_dir = scratch_folder("cli_out");
  std::string text;
  EXPECT_EQ(run(tool + " --help", text, log), 0);
  EXPECT_NE(text.find("usage: export_dataset"), std::string::npos) << text;
  EXPECT_EQ(run(tool, text, log), 2);
  EXPECT_NE(text.find("either --bag"), std::string::npos) << text;
  EXPECT_EQ(run(tool + " --bag " + bag_, text, log), 2);
  EXPECT_NE(text.find("--out is required"), std::string::npos) << text;
  EXPECT_EQ(run(tool + " --bag " + bag_ + " --out x.h5 --frobnicate", text, log), 2);
  EXPECT_EQ(run(tool + " --bag " + dir_ + "/nope.bag --out " + out_dir + "/a.h5", text, log), 1);
  EXPECT_NE(text.find("does not exist"), std::string::npos) << text;

  EXPECT_EQ(run(tool + " --bag " + bag_ + " --out " + out_dir + "/a.h5", text, log), 0) << text;
  EXPECT_NE(text.find("3 episodes (3000 steps; 1 incomplete dropped), 200 queries, 198 labels, 2 reward-model"),
            std::string::npos)
      << text;
  EXPECT_EQ(run(tool + " --bag " + bag_ + " --out " + out_dir + "/a.h5", text, log), 1);  // never overwrites
  EXPECT_NE(text.find("exists"), std::string::npos) << text;

  // A query whose episode is not in the bags: an error, and nothing (not even the temporary file) is left.
  write_bag(dir_ + "/no_steps.bag", *fixture_, {true, true, true, false});
  EXPECT_EQ(run(tool + " --bag " + dir_ + "/no_steps.bag --out " + out_dir + "/b.h5", text, log), 1);
  EXPECT_NE(text.find("not a complete episode"), std::string::npos) << text;
  std::vector<std::string> left;
  for (const auto& e : fs::directory_iterator(out_dir)) left.push_back(e.path().filename().string());
  EXPECT_EQ(left, std::vector<std::string>{"a.h5"});

  // Episodes only (e.g. a SAC run): empty query and label tables, which both readers read; training refuses.
  write_bag(dir_ + "/steps_only.bag", *fixture_, {true, false, false, true});
  EXPECT_EQ(run(tool + " --bag " + dir_ + "/steps_only.bag --out " + out_dir + "/e.h5 --quiet", text, log), 0)
      << text;
  EXPECT_NE(text.find("3 episodes (3000 steps; 1 incomplete dropped), 0 queries, 0 labels"), std::string::npos)
      << text;
  const RecordedRuns steps_only = read_dataset_h5(out_dir + "/e.h5");
  EXPECT_EQ(steps_only.runs.at(0).steps.size(), 3000u);
  EXPECT_NE(error_of([&] { BagDataset::from_runs(steps_only); }).find("nothing to train on"), std::string::npos);
  const std::string example = "/usr/bin/python3 " + std::string(SURF_DATASET_SCRIPTS) + "/dataset_pairs_example.py ";
  EXPECT_EQ(run(example + out_dir + "/e.h5", text, log), 1) << text;
  EXPECT_NE(text.find("no labelled pairs"), std::string::npos) << text;
  fs::remove(out_dir + "/e.h5");

  // --run: the run folder's bag.
  const std::string run_dir = scratch_folder("run_folder");
  fs::copy_file(bag_, run_dir + "/run.bag");
  EXPECT_EQ(run(tool + " --run " + run_dir + " --out " + out_dir + "/c.h5 --quiet", text, log), 0) << text;
  EXPECT_EQ(file_text(out_dir + "/c.h5").size() > 0, true);
  const std::string empty_run = scratch_folder("in_process_run");
  EXPECT_EQ(run(tool + " --run " + empty_run + " --out " + out_dir + "/d.h5", text, log), 1);
  EXPECT_NE(text.find("no run.bag"), std::string::npos) << text;
}

TEST_F(DatasetH5, PythonReaderBuildsTheLabelledPairs) {
  int first = 0, second = 0, equal = 0;
  for (int i = 3; i < 198; ++i) {
    const Preference p = i < 5 ? Preference::kEqual : fixture_->oracle[i];
    (p == Preference::kFirst ? first : p == Preference::kSecond ? second : equal)++;
  }
  std::string text;
  const std::string script = std::string(SURF_DATASET_SCRIPTS) + "/dataset_pairs_example.py";
  ASSERT_EQ(run("/usr/bin/python3 " + script + " " + h5_, text, dir_ + "/py.log"), 0) << text;
  EXPECT_NE(text.find("195 labelled segment pairs of 60 steps"), std::string::npos) << text;
  EXPECT_NE(text.find("first " + std::to_string(first) + ", second " + std::to_string(second) + ", equal " +
                      std::to_string(equal)),
            std::string::npos)
      << text;
  // The pairs are the bag's: the script prints the sum of the squared features of both segments.
  const BagDataset a = BagDataset::read({bag_}, {false, 2.0});
  const double sum = a.pairs().first.cast<double>().squaredNorm() + a.pairs().second.cast<double>().squaredNorm();
  char expected[64];
  std::snprintf(expected, sizeof expected, "feature checksum %.6e", sum);
  EXPECT_NE(text.find(expected), std::string::npos) << text << "\nexpected " << expected;

  // Another layout version is refused by name.
  const std::string other = dir_ + "/other_version.h5";
  fs::copy_file(h5_, other, fs::copy_options::overwrite_existing);
  {
    h5::Handle f(H5Fopen(other.c_str(), H5F_ACC_RDWR, H5P_DEFAULT));
    H5Adelete(f.get(), "layout_version");
    h5::Node(std::move(f), other, "/").attribute("layout_version", int64_t(kDatasetLayoutVersion + 1));
  }
  EXPECT_EQ(run("/usr/bin/python3 " + script + " " + other, text, dir_ + "/py.log"), 1) << text;
  EXPECT_NE(text.find("layout version 2"), std::string::npos) << text;
  // So are a missing group and a shape that does not match.
  const std::string damaged = dir_ + "/damaged.h5";
  for (const std::string what : {"group", "shape"}) {
    fs::copy_file(h5_, damaged, fs::copy_options::overwrite_existing);
    {
      h5::Handle f(H5Fopen(damaged.c_str(), H5F_ACC_RDWR, H5P_DEFAULT));
      if (what == "group") {
        H5Ldelete(f.get(), "/labels", H5P_DEFAULT);
      } else {
        H5Ldelete(f.get(), "/episodes/episode_2/rewards", H5P_DEFAULT);
        h5::Node(h5::Handle(H5Gopen2(f.get(), "/episodes/episode_2", H5P_DEFAULT)), damaged, "/episodes/episode_2")
            .dataset("rewards", {999}, std::vector<double>(999, 0.0));
      }
    }
    EXPECT_EQ(run("/usr/bin/python3 " + script + " " + damaged, text, dir_ + "/py.log"), 1) << text;
    EXPECT_NE(text.find(what == "group" ? "missing group /labels"
                                        : "/episodes/episode_2/rewards has shape [999], expected [1000]"),
              std::string::npos)
        << text;
  }
}

}  // namespace
}  // namespace surf_reward::test
