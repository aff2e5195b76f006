// train_offline without a master: a fixture bag of real walker-walk data is read back exactly, training beats
// chance on held-out folds, the output folder loads, every bad input gives its message, and the command line
// follows its exit-code contract. (PPE's Morse net: train_offline_morse_test.cpp, the same suite.)
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <rosbag/bag.h>
#include <std_msgs/String.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "bag_dataset.h"
#include "offline_trainer.h"
#include "surf/loop/preference_learner.h"
#include "surf/tasks/task.h"
#include "train_offline_fixture.h"
#include "train_offline_suite.h"

namespace surf_reward::test {
namespace {

namespace fs = std::filesystem;
using surf::teacher::Preference;

TEST_F(TrainOffline, RebuildsWhatWasWritten) {
  const Fixture& f = *fixture_;
  const BagDataset data = read({bag_});
  const auto& c = data.counts();
  EXPECT_EQ(c.bags, 1);
  EXPECT_EQ(c.runs, 1);
  EXPECT_EQ(c.queries, 200);
  EXPECT_EQ(c.labels, 198);  // the last two are unanswered; the resend is not a new label
  EXPECT_EQ(c.unanswered_queries, 2);
  EXPECT_EQ(c.skipped, 3);
  EXPECT_EQ(c.duplicate_labels, 1);
  EXPECT_EQ(c.transitions, int64_t(f.transitions.size()));
  EXPECT_EQ(c.episodes, 3);
  EXPECT_EQ(c.incomplete_episodes, 1);           // the unfinished last one
  EXPECT_EQ(c.queries_without_true_rewards, 0);  // query 6's come from its episode
  EXPECT_EQ(data.task(), "walker-walk");
  EXPECT_EQ(data.obs_dim(), 24);
  EXPECT_EQ(data.action_dim(), 6);
  EXPECT_EQ(data.commit(), "fixture");
  EXPECT_EQ(data.config().seed, f.config.seed);
  EXPECT_EQ(data.labels_received(), 198);
  EXPECT_EQ(data.segment_length(), 60);
  EXPECT_EQ(data.label_window_start(), 5);
  EXPECT_EQ(data.label_window_steps(), 50);
  ASSERT_EQ(data.pairs().size(), 195);
  ASSERT_EQ(data.episodes().num_episodes(), 3);
  for (int e = 0; e < 3; ++e) EXPECT_EQ(data.episodes().episode_length(e), 1000);

  // Pair j is query 1003 + j: features, true rewards, labels and origins as cut.
  for (int j : {0, 3, 47, 194}) {
    const int q = 3 + j;
    EXPECT_EQ(data.query_ids()[j], uint64_t(1000 + q));
    EXPECT_EQ(data.pairs().first.middleRows(j * 60, 60), f.pairs.first.middleRows(q * 60, 60)) << j;
    EXPECT_EQ(data.pairs().second.middleRows(j * 60, 60), f.pairs.second.middleRows(q * 60, 60)) << j;
    EXPECT_EQ(data.pairs().reward_first.row(j), f.pairs.reward_first.row(q)) << j;
    EXPECT_EQ(data.pairs().origins[j], f.pairs.origins[q]) << j;
    EXPECT_EQ(data.preferences()[j], q < 5 ? Preference::kEqual : f.oracle[q]) << j;
  }
  // The judged pairs are steps 5..54 of the recorded ones.
  EXPECT_TRUE(data.has_whole_segments());
  ASSERT_EQ(data.judged_pairs().size(), 195);
  EXPECT_EQ(data.judged_pairs().length, 50);
  EXPECT_EQ(data.judged_pairs().second.middleRows(47 * 50, 50), f.pairs.second.middleRows(50 * 60 + 5, 50));
  EXPECT_EQ(data.judged_pairs().reward_first.row(47), f.pairs.reward_first.row(50).segment(5, 50));
  EXPECT_EQ(data.judged_pairs().origins[47].start_first, f.pairs.origins[50].start_first + 5);
  // The human-teacher query's true rewards were rebuilt from the transitions.
  EXPECT_EQ(data.pairs().reward_second.row(3), f.pairs.reward_second.row(6));
  // The episodes are the recorded steps.
  surf::Rng rng(1);
  const auto cut = data.episodes().sample_pairs(5, 50, rng);
  for (int i = 0; i < 5; ++i) {
    const auto& t = f.transitions[cut.origins[i].episode_first * 1000 + cut.origins[i].start_first + 7];
    EXPECT_EQ(cut.first(i * 50 + 7, 0), t.obs[0]);
    EXPECT_EQ(cut.first(i * 50 + 7, 24), t.action[0]);
    EXPECT_FLOAT_EQ(cut.reward_first(i, 7), float(t.true_reward));
  }
  EXPECT_NE(data.summary().find("labelled pairs 195"), std::string::npos) << data.summary();
}

TEST_F(TrainOffline, ReportsProgressWithAnEta) {
  testing::internal::CaptureStderr();
  BagDataset::read({bag_}, {true, 0.0});  // a line per message
  const std::string progress = testing::internal::GetCapturedStderr();
  EXPECT_NE(progress.find("train_offline: reading " + bag_ + ": 1000/"), std::string::npos)
      << progress.substr(0, 300);
  EXPECT_NE(progress.find("ETA"), std::string::npos);
  testing::internal::CaptureStderr();
  read({bag_});
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
}

TEST_F(TrainOffline, CombinesBagsOfOneRunAndOfSeveralRuns) {
  // One run split over two bags (both carry the latched config).
  BagContents steps_only{true, false, false, true}, labels_only{true, true, true, false};
  write_bag(dir_ + "/split_a.bag", *fixture_, steps_only);
  write_bag(dir_ + "/split_b.bag", *fixture_, labels_only);
  const BagDataset split = read({dir_ + "/split_a.bag", dir_ + "/split_b.bag"});
  EXPECT_EQ(split.counts().runs, 1);
  EXPECT_EQ(split.pairs().size(), 195);
  EXPECT_EQ(split.episodes().num_episodes(), 3);
  EXPECT_EQ(split.pairs().first, read({bag_}).pairs().first);

  // A second run of the same task (other seed): its query ids may repeat, its pairs add up.
  Fixture other = *fixture_;
  other.config.seed += 1;
  other.config_text = "commit: fixture\nrun_folder: /tmp/other-run\n" + other.config.to_yaml();
  write_bag(dir_ + "/other_run.bag", other);
  const BagDataset two = read({bag_, dir_ + "/other_run.bag"});
  EXPECT_EQ(two.counts().runs, 2);
  EXPECT_EQ(two.pairs().size(), 390);
  EXPECT_EQ(two.episodes().num_episodes(), 6);
  EXPECT_EQ(two.config().seed, fixture_->config.seed);  // the first bag's run
}

TEST_F(TrainOffline, SurfBeatsChanceOnHeldOutFoldsAndAgreesWithTrueReturns) {
  const BagDataset data = read({bag_});
  // Fewer Adam steps and a 128-pair unlabelled batch (mu 1) keep this test short.
  const auto config =
      training_config(data.config(), OfflineMethod::kSurf, {"reward.surf_update=100", "surf.mu=1"}, "", {});
  OfflineTrainer trainer(data, config, quiet_options(OfflineMethod::kSurf, 3));
  const OfflineReport r = trainer.run();
  EXPECT_EQ(r.labelled_pairs, 195);
  EXPECT_EQ(r.equal_labels, 2);
  EXPECT_EQ(r.unlabelled_pairs, 198 * config.surf.unlabelled_ratio);
  ASSERT_EQ(r.folds.size(), 3u);
  int judged = 0, tested = 0;
  for (const auto& fold : r.folds) {
    judged += fold.judged;
    tested += fold.test_pairs;
    EXPECT_EQ(fold.train_pairs + fold.test_pairs, 195);
    EXPECT_EQ(fold.steps, surf::reward::surf_iterations(100, fold.train_pairs, config.reward.batch));
    EXPECT_GT(fold.accuracy, 0.5) << fold.fold;
  }
  EXPECT_EQ(tested, 195);
  EXPECT_EQ(judged, 193);  // EQUAL labels are not judged
  EXPECT_GT(r.accuracy_mean, 0.6);
  EXPECT_TRUE(std::isfinite(r.accuracy_std));
  EXPECT_EQ(r.final_update.steps, surf::reward::surf_iterations(100, 195, config.reward.batch));
  EXPECT_GT(r.agreement_pairs, 900);
  EXPECT_GT(r.agreement, 0.6);
  std::printf("surf on the fixture: held-out %.3f +- %.3f, agreement %.3f, %.1f s\n", r.accuracy_mean,
              r.accuracy_std, r.agreement, r.total_seconds);
}

TEST_F(TrainOffline, PebbleAndSupervisedAreDeterministicPerSeed) {
  const BagDataset data = read({bag_});
  for (auto method : {OfflineMethod::kPebble, OfflineMethod::kSupervised}) {
    const auto config =
        training_config(data.config(), method, {"reward.pebble_epochs=3", "reward.surf_update=20"}, "", {});
    EXPECT_EQ(config.method, method == OfflineMethod::kPebble ? "pebble" : "surf");
    OfflineTrainer a(data, config, quiet_options(method, 2)), b(data, config, quiet_options(method, 2));
    const auto ra = a.run(), rb = b.run();
    ASSERT_EQ(ra.folds.size(), 2u);
    EXPECT_EQ(ra.folds[0].accuracy, rb.folds[0].accuracy);
    EXPECT_EQ(ra.folds[1].accuracy, rb.folds[1].accuracy);
    EXPECT_EQ(ra.agreement, rb.agreement);
    EXPECT_EQ(ra.unlabelled_pairs, 0);
    if (method == OfflineMethod::kPebble) {
      EXPECT_LE(ra.final_update.epochs, 3);
    }
    const auto features = data.pairs().first.topRows(120);
    EXPECT_EQ(a.model().predict(features), b.model().predict(features));
    OfflineTrainer c(
        data,
        training_config(data.config(), method, {"reward.pebble_epochs=3", "reward.surf_update=20"}, "", 99),
        quiet_options(method, 0));
    const auto rc = c.run();
    EXPECT_TRUE(rc.folds.empty());
    EXPECT_NE(a.model().predict(features), c.model().predict(features));
    // The final model does not depend on the number of folds.
    OfflineTrainer d(data, config, quiet_options(method, 0));
    d.run();
    EXPECT_EQ(a.model().predict(features), d.model().predict(features));
  }
}

TEST_F(TrainOffline, OutputFolderLoadsAsARunFolder) {
  const BagDataset data = read({bag_});
  const auto config =
      training_config(data.config(), OfflineMethod::kSupervised, {"reward.surf_update=20"}, "fp32", 5);
  OfflineTrainer trainer(data, config, quiet_options(OfflineMethod::kSupervised, 2));
  const auto report = trainer.run();
  const std::string out = dir_ + "/out_supervised";
  trainer.write(out, report, {bag_});

  // What reward_model_server's ~load does: resolved config, the task's dims, the ensemble, the checkpoint.
  const auto loaded = surf::load_resolved_config(out + "/config.yaml");
  EXPECT_EQ(loaded.task, "walker-walk");
  EXPECT_EQ(loaded.method, "surf");
  EXPECT_FALSE(loaded.surf.ssl);
  EXPECT_FALSE(loaded.surf.tda);
  EXPECT_EQ(loaded.seed, 5u);
  EXPECT_EQ(loaded.precision, "fp32");
  const auto spec = surf::make_task(loaded.task)->spec();
  surf::Rng rng(0);
  surf::reward::RewardEnsemble ensemble(surf::reward_ensemble_config(loaded, spec.obs_dim, spec.action_dim),
                                        rng);
  ensemble.load(out + "/checkpoint/reward.ckpt");
  const auto features = data.pairs().second.topRows(300);
  EXPECT_EQ(ensemble.predict(features), trainer.model().predict(features));

  std::ifstream json(out + "/train_offline.json");
  std::stringstream text;
  text << json.rdbuf();
  EXPECT_NE(text.str().find("\"method\": \"supervised\""), std::string::npos) << text.str();
  EXPECT_NE(text.str().find("\"heldout_accuracy_mean\": 0."), std::string::npos) << text.str();
  EXPECT_NE(text.str().find("\"labelled_pairs\": 195"), std::string::npos) << text.str();
  // Never overwrites: a second write into the same folder is refused.
  EXPECT_NE(error_of([&] { trainer.write(out, report, {bag_}); }).find("not empty"), std::string::npos);
}

TEST_F(TrainOffline, MissingFilesAndTopicsAreNamed) {
  EXPECT_NE(error_of([&] { read({dir_ + "/nope.bag"}); }).find("does not exist"), std::string::npos);
  write_bag(dir_ + "/no_config.bag", *fixture_, {false, true, true, true});
  EXPECT_NE(error_of([&] { read({dir_ + "/no_config.bag"}); }).find("no /surf/config"), std::string::npos);
  write_bag(dir_ + "/no_queries.bag", *fixture_, {true, false, true, true});
  const std::string no_queries = error_of([&] { read({dir_ + "/no_queries.bag"}); });
  EXPECT_NE(no_queries.find("no /surf/queries"), std::string::npos) << no_queries;
  write_bag(dir_ + "/no_labels.bag", *fixture_, {true, true, false, true});
  EXPECT_NE(error_of([&] { read({dir_ + "/no_labels.bag"}); }).find("no /surf/labels"), std::string::npos);
  Fixture skipped = *fixture_;
  for (auto& l : skipped.labels) l.choice = surf_msgs::PreferenceLabel::SKIP;
  write_bag(dir_ + "/all_skip.bag", skipped);
  EXPECT_NE(error_of([&] { read({dir_ + "/all_skip.bag"}); }).find("all 198 labels are SKIP"),
            std::string::npos);
  // A wrong type on a contract topic.
  {
    rosbag::Bag bag(dir_ + "/wrong_type.bag", rosbag::bagmode::Write);
    std_msgs::String s;
    s.data = fixture_->config_text;
    bag.write(kConfigTopic, ros::Time(1.0), s);
    bag.write(kLabelsTopic, ros::Time(2.0), s);
  }
  const std::string wrong = error_of([&] { read({dir_ + "/wrong_type.bag"}); });
  EXPECT_NE(wrong.find("carries std_msgs/String, expected surf_msgs/PreferenceLabel"), std::string::npos)
      << wrong;
}

TEST_F(TrainOffline, TruncatedAndUnindexedBagsSayToReindex) {
  const std::string cut = dir_ + "/cut.bag";
  fs::copy_file(bag_, cut, fs::copy_options::overwrite_existing);
  fs::resize_file(cut, fs::file_size(bag_) * 6 / 10);
  const std::string e = error_of([&] { read({cut}); });
  EXPECT_NE(e.find("rosbag reindex " + cut), std::string::npos) << e;

  // A recorder killed mid-recording leaves an unindexed .bag.active.
  const std::string active = dir_ + "/killed.bag.active";
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    rosbag::Bag bag(active, rosbag::bagmode::Write);
    for (const auto& t : fixture_->transitions)
      bag.write(kTransitionsTopic, ros::Time(1.0 + 1e-3 * t.step), t);
    ::_exit(0);  // no close(): no index
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(fs::exists(active));
  const std::string u = error_of([&] { read({active}); });
  EXPECT_NE(u.find("no index"), std::string::npos) << u;
  EXPECT_NE(u.find("rosbag reindex " + active), std::string::npos) << u;
}

TEST_F(TrainOffline, BadLabelsAndMessagesAreRefused) {
  Fixture f = *fixture_;
  surf_msgs::PreferenceLabel stray = f.labels.back();
  stray.query_id = 5000;
  f.labels.push_back(stray);
  stray.query_id = 5001;
  f.labels.push_back(stray);
  write_bag(dir_ + "/stray.bag", f);
  const std::string unknown = error_of([&] { read({dir_ + "/stray.bag"}); });
  EXPECT_NE(unknown.find("ids 5000, 5001"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find(dir_ + "/stray.bag"), std::string::npos) << unknown;

  f = *fixture_;
  surf_msgs::PreferenceLabel flip = f.labels[20];
  flip.choice = flip.choice == surf_msgs::PreferenceLabel::FIRST ? surf_msgs::PreferenceLabel::SECOND
                                                                 : surf_msgs::PreferenceLabel::FIRST;
  f.labels.push_back(flip);
  write_bag(dir_ + "/conflict.bag", f);
  const std::string conflict = error_of([&] { read({dir_ + "/conflict.bag"}); });
  EXPECT_NE(conflict.find("query " + std::to_string(flip.query_id) + " has two different labels"),
            std::string::npos)
      << conflict;

  f = *fixture_;
  f.labels[30].choice = 7;
  write_bag(dir_ + "/bad_choice.bag", f);
  EXPECT_NE(error_of([&] { read({dir_ + "/bad_choice.bag"}); }).find("choice 7"), std::string::npos);

  f = *fixture_;
  f.transitions[1234].obs[3] = NAN;
  write_bag(dir_ + "/nan.bag", f);
  const std::string nan = error_of([&] { read({dir_ + "/nan.bag"}); });
  EXPECT_NE(nan.find("step 1234: NaN"), std::string::npos) << nan;

  f = *fixture_;
  f.queries[40].second.obs.pop_back();
  write_bag(dir_ + "/short.bag", f);
  const std::string short_query = error_of([&] { read({dir_ + "/short.bag"}); });
  EXPECT_NE(short_query.find("query 1040"), std::string::npos) << short_query;

  // Different tasks cannot be combined.
  auto cheetah = surf::load_experiment_config(SURF_CONFIG_DEFAULT, "smoke", {"task=cheetah-run"});
  {
    rosbag::Bag bag(dir_ + "/cheetah.bag", rosbag::bagmode::Write);
    std_msgs::String s;
    s.data = "commit: x\n" + cheetah.to_yaml();
    bag.write(kConfigTopic, ros::Time(1.0), s);
  }
  const std::string tasks = error_of([&] { read({bag_, dir_ + "/cheetah.bag"}); });
  EXPECT_NE(tasks.find("different tasks"), std::string::npos) << tasks;
  EXPECT_NE(tasks.find("cheetah-run"), std::string::npos) << tasks;
}

TEST_F(TrainOffline, PixelRunsAreRefusedByName) {
  const surf::ExperimentConfig pixels = surf::load_experiment_config(
      SURF_CONFIG_DEFAULT, "smoke", {"method=surf", "observation=pixels", "schedule.unsup_steps=0"});
  for (OfflineMethod m : {OfflineMethod::kSurf, OfflineMethod::kPebble, OfflineMethod::kSupervised}) {
    const std::string error = error_of([&] { training_config(pixels, m, {}, "", {}); });
    EXPECT_NE(error.find("the recorded run learnt from pixels"), std::string::npos) << error;
  }
}

TEST_F(TrainOffline, MethodsCheckTheirData) {
  // A PEBBLE run's 50-step segments have no margin for SURF's crops; pebble and supervised train on them.
  FixtureOptions o;
  o.method = "pebble";
  o.episodes = 1;
  o.queries = 30;
  const Fixture pebble = make_fixture(o);
  write_bag(dir_ + "/pebble.bag", pebble);
  const BagDataset p = read({dir_ + "/pebble.bag"});
  EXPECT_EQ(p.segment_length(), 50);
  EXPECT_EQ(p.label_window_start(), 0);
  const std::string surf_error = error_of([&] {
    OfflineTrainer(p, training_config(p.config(), OfflineMethod::kSurf, {}, "", {}),
                   quiet_options(OfflineMethod::kSurf, 2));
  });
  EXPECT_NE(surf_error.find("method surf needs segments with a margin"), std::string::npos) << surf_error;
  OfflineTrainer ok(p,
                    training_config(p.config(), OfflineMethod::kPebble, {"reward.pebble_epochs=2"}, "", {}),
                    quiet_options(OfflineMethod::kPebble, 2));
  EXPECT_EQ(ok.run().folds.size(), 2u);

  // PEBBLE and SURF runs together: judged windows only, so pebble / supervised train and surf refuses.
  const BagDataset mixed = read({bag_, dir_ + "/pebble.bag"});
  EXPECT_FALSE(mixed.has_whole_segments());
  EXPECT_EQ(mixed.judged_pairs().size(), 195 + p.judged_pairs().size());
  EXPECT_EQ(mixed.judged_pairs().length, 50);
  EXPECT_EQ(mixed.judged_pairs().first.bottomRows(50), p.judged_pairs().first.bottomRows(50));
  EXPECT_NE(mixed.summary().find("segments of several shapes"), std::string::npos) << mixed.summary();
  const std::string mixed_error = error_of([&] {
    OfflineTrainer(mixed, training_config(mixed.config(), OfflineMethod::kSurf, {}, "", {}),
                   quiet_options(OfflineMethod::kSurf, 2));
  });
  EXPECT_NE(mixed_error.find("mix segment shapes"), std::string::npos) << mixed_error;
  OfflineTrainer mixed_supervised(
      mixed, training_config(mixed.config(), OfflineMethod::kSupervised, {"reward.surf_update=10"}, "", {}),
      quiet_options(OfflineMethod::kSupervised, 2));
  EXPECT_EQ(mixed_supervised.run().labelled_pairs, mixed.judged_pairs().size());

  // Without transitions: no unlabelled pairs for SSL, no agreement; supervised still trains.
  write_bag(dir_ + "/no_steps.bag", *fixture_, {true, true, true, false});
  const BagDataset d = read({dir_ + "/no_steps.bag"});
  EXPECT_FALSE(d.has_transitions());
  EXPECT_EQ(d.counts().queries_without_true_rewards, 1);  // the human-teacher query
  const std::string ssl = error_of([&] {
    OfflineTrainer(d, training_config(d.config(), OfflineMethod::kSurf, {}, "", {}),
                   quiet_options(OfflineMethod::kSurf, 2));
  });
  EXPECT_NE(ssl.find("no complete episode on /surf/transitions"), std::string::npos) << ssl;
  OfflineTrainer sup(
      d, training_config(d.config(), OfflineMethod::kSupervised, {"reward.surf_update=10"}, "", {}),
      quiet_options(OfflineMethod::kSupervised, 0));
  EXPECT_TRUE(std::isnan(sup.run().agreement));

  // Bad options.
  const BagDataset data = read({bag_});
  EXPECT_NE(error_of([&] {
              training_config(data.config(), OfflineMethod::kSurf, {"reward.nope=1"}, "", {});
            }).find("nope"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              training_config(data.config(), OfflineMethod::kSurf, {"task=cheetah-run"}, "", {});
            }).find("the task is the bags'"),
            std::string::npos);
  EXPECT_THROW(training_config(data.config(), OfflineMethod::kSurf, {}, "fp16", {}), std::invalid_argument);
  EXPECT_THROW(parse_offline_method("sac"), std::invalid_argument);
  const std::string folds = error_of([&] {
    OfflineTrainer(p, training_config(p.config(), OfflineMethod::kPebble, {}, "", {}),
                   quiet_options(OfflineMethod::kPebble, 50));
  });
  EXPECT_NE(folds.find("needs at least 50 labelled pairs"), std::string::npos) << folds;
}

// Runs the tool; returns its exit code and puts stdout + stderr in `output`.
int run_tool(const std::string& arguments, std::string& output, const std::string& log) {
  const int status =
      std::system((std::string(TRAIN_OFFLINE_BIN) + " " + arguments + " > " + log + " 2>&1").c_str());
  std::ifstream in(log);
  std::stringstream text;
  text << in.rdbuf();
  output = text.str();
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST_F(TrainOffline, CommandLine) {
  const std::string log = dir_ + "/cli.log", out = dir_ + "/cli_out";
  std::string text;
  EXPECT_EQ(run_tool("--help", text, log), 0);
  EXPECT_NE(text.find("usage: train_offline"), std::string::npos) << text;
  EXPECT_EQ(run_tool("", text, log), 2);
  EXPECT_NE(text.find("--bag is required"), std::string::npos) << text;
  EXPECT_EQ(run_tool("--bag " + bag_ + " --method sac --out " + out, text, log), 2);
  EXPECT_NE(text.find("method 'sac'"), std::string::npos) << text;
  EXPECT_EQ(run_tool("--bag " + bag_ + " --method surf --out " + out + " --folds x", text, log), 2);
  EXPECT_EQ(run_tool("--bag " + bag_ + " --method surf --out " + out + " --set reward.bogus=1", text, log),
            2);
  EXPECT_NE(text.find("bogus"), std::string::npos) << text;
  EXPECT_FALSE(fs::exists(out + "/config.yaml"));

  const std::string cut = dir_ + "/cli_cut.bag";
  fs::copy_file(bag_, cut, fs::copy_options::overwrite_existing);
  fs::resize_file(cut, fs::file_size(bag_) / 2);
  EXPECT_EQ(run_tool("--bag " + cut + " --method supervised --out " + out, text, log), 1);
  EXPECT_NE(text.find("rosbag reindex"), std::string::npos) << text;
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1) << text;  // one line

  const std::string ok = "--bag " + bag_ + " --method supervised --out " + out +
                         " --folds 2 --set reward.surf_update=20 --precision fp32 --quiet";
  EXPECT_EQ(run_tool(ok, text, log), 0) << text;
  EXPECT_NE(text.find("held-out label accuracy"), std::string::npos) << text;
  EXPECT_NE(text.find("fold 2/2"), std::string::npos) << text;
  EXPECT_TRUE(fs::exists(out + "/config.yaml"));
  EXPECT_TRUE(fs::exists(out + "/checkpoint/reward.ckpt"));
  EXPECT_TRUE(fs::exists(out + "/train_offline.json"));
  EXPECT_EQ(surf::load_resolved_config(out + "/config.yaml").reward.surf_update, 20);
  EXPECT_EQ(run_tool(ok, text, log), 1);  // the folder now holds a result
  EXPECT_NE(text.find("not empty"), std::string::npos) << text;
}

}  // namespace
}  // namespace surf_reward::test
