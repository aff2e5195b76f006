// What a user sees of a run (issue 22): the remaining-time estimate that counts the feedback rounds still to come,
// progress lines inside a feedback round, and the summary at the end (printed and in summary.txt).
#include "surf/loop/run_eta.h"
#include "surf/loop/run_recorder.h"
#include "surf/loop/run_summary.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "surf/reward/reward_update.h"

namespace surf {
namespace {

ExperimentConfig smoke(const std::string& method, std::vector<std::string> extra = {}) {
  extra.push_back("method=" + method);
  extra.push_back("precision=fp32");
  return load_experiment_config(SURF_CONFIG_DEFAULT, "smoke", extra);
}

std::string read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(RunEta, CountsTheStepsAtTheRateOutsideRoundsAndTheRoundsStillToCome) {
  // smoke: 3000 steps, rounds of 10 queries at steps 1000 and 2000 (budget 20), surf_update 20, batch 128.
  const ExperimentConfig c = smoke("surf");
  RunEta eta(c);
  ASSERT_EQ(eta.rounds_planned(), 2);
  EXPECT_EQ(eta.round_number(1000), 1);
  EXPECT_EQ(eta.round_number(1500), 2);
  // No round measured yet: the steps alone, 100 steps in 10 s -> 2900 steps left = 290 s.
  EXPECT_FALSE(eta.rounds_measured());
  EXPECT_DOUBLE_EQ(eta.remaining_seconds(100, 10.0), 290.0);
  EXPECT_TRUE(std::isnan(eta.remaining_seconds(0, 0.0)));

  // Round 1 at step 1000: 10 labels, 2 reward steps, 4 s. Step 1500 after 119 s: 115 s of stepping for 1500 steps.
  FeedbackRoundStats r;
  r.round = 0;
  r.asked = r.labelled = r.total_feedback = r.labelled_feedback = 10;
  r.update.steps = reward::surf_iterations(20, 10, 128);
  ASSERT_EQ(r.update.steps, 2);
  r.seconds = 4.0;
  eta.add_round(r);
  // Left: 1500 steps at 115/1500 s each, plus round 2 (20 labels: ceil(20*20/128) = 4 steps at 2 s per step).
  EXPECT_NEAR(eta.remaining_seconds(1500, 119.0), 1500 * 115.0 / 1500 + 4 * 2.0, 1e-9);
  // A resumed process times only its own steps.
  EXPECT_NEAR(eta.remaining_seconds(1500, 19.0, 1400), 1500 * (19.0 - 4.0) / 100 + 8.0, 1e-9);
  // ... and knows the rounds before its resume (feedback.csv): their cost counts, their time is not in its 15 s.
  RunEta resumed(c);
  resumed.add_round(r, /*this_process=*/false);
  EXPECT_TRUE(resumed.rounds_measured());
  EXPECT_NEAR(resumed.remaining_seconds(1500, 15.0, 1400), 1500 * 15.0 / 100 + 8.0, 1e-9);
}

// A pixel SURF session trains reward_update * ceil(min(labelled, capacity) / batch) iterations of each member
// (update.steps counts them all); the sessions to come are priced from that, not from the state formula.
TEST(RunEta, PricesPixelSessionsByTheirIterations) {
  // Sessions of 10 queries at steps 500 and 1000 (budget 20); surf_update 2, batch 8, 2 members.
  const std::vector<std::string> pixels = {
      "observation=pixels", "steps=1500", "schedule.seed_steps=500", "schedule.unsup_steps=0",
      "feedback.budget=20", "feedback.per_round=10", "feedback.interval=500", "reward.batch=8",
      "reward.surf_update=2", "reward.ensemble=2"};
  const ExperimentConfig c = smoke("surf", pixels);
  ASSERT_TRUE(c.pixels_run());
  RunEta eta(c);
  ASSERT_EQ(eta.rounds_planned(), 2);
  EXPECT_EQ(eta.rounds_left_seconds(600), 0.0);  // nothing measured yet
  FeedbackRoundStats r;
  r.asked = r.labelled = r.total_feedback = r.labelled_feedback = 10;
  r.update.steps = 2 * 2 * 2;  // 2 * ceil(10 / 8) iterations x 2 members
  r.seconds = 16.0;            // 2 s per member iteration
  eta.add_round(r);
  EXPECT_DOUBLE_EQ(eta.process_round_seconds(), 16.0);
  // Session 2: 20 labels, 2 * ceil(20 / 8) = 6 iterations x 2 members x 2 s (the state formula: ceil(2*20/8) = 5).
  EXPECT_DOUBLE_EQ(eta.rounds_left_seconds(600), 24.0);
  EXPECT_DOUBLE_EQ(eta.rounds_left_seconds(1000), 0.0);
  // SURF-pixel keeps at most pixels.labelled_capacity pairs: 12 of the 20, 2 * ceil(12 / 8) = 4 iterations.
  std::vector<std::string> capped = pixels;
  capped.push_back("pixels.labelled_capacity=12");
  RunEta small(smoke("surf", capped));
  small.add_round(r);
  EXPECT_DOUBLE_EQ(small.rounds_left_seconds(600), 16.0);
}

// A smoke SURF run in `folder` with checkpoints every 1500 steps, stopped at step 1600 (round 1 at 1000,
// checkpoint at 1500). Returns the recorder options to resume it with; `rounds_measured`: its ETA's, at the stop.
RunRecorderOptions run_and_stop_at_1600(const ExperimentConfig& c, const std::string& folder, std::ostream& sink,
                                        bool* rounds_measured = nullptr) {
  std::filesystem::remove_all(folder);
  RunRecorderOptions options;
  options.folder = folder;
  options.progress = &sink;
  options.progress_every_s = 0;
  Experiment experiment(c);
  RunRecorder recorder(experiment, options);
  while (experiment.step_count() < 1600) experiment.step(&recorder);
  if (rounds_measured) *rounds_measured = recorder.eta().rounds_measured();
  options.resume = true;
  return options;
}

// A run resumed after its first round prices the rounds to come from feedback.csv before it runs one itself.
TEST(RunEta, AResumedRecorderReadsTheRoundsOfItsFeedbackCsv) {
  const std::string folder = ::testing::TempDir() + "/surf_run_eta_resume_test";
  const ExperimentConfig c = smoke("surf", {"schedule.checkpoint_every=1500"});
  std::ostringstream sink;
  bool measured = false;
  RunRecorderOptions options = run_and_stop_at_1600(c, folder, sink, &measured);
  EXPECT_TRUE(measured);
  Experiment experiment(c);
  experiment.load_checkpoint(folder + "/checkpoint");
  ASSERT_EQ(experiment.step_count(), 1500);
  RunRecorder recorder(experiment, options);
  EXPECT_TRUE(recorder.eta().rounds_measured());
  // With no round measured, round 2 would be left out: a finite estimate above the steps alone shows it counted.
  RunEta fresh(c);
  EXPECT_GT(recorder.eta().remaining_seconds(1600, 10.0, 1500), fresh.remaining_seconds(1600, 10.0, 1500));
  std::filesystem::remove_all(folder);
}

TEST(RunProgress, ReportsInsideRoundsAndEndsWithASummary) {
  const std::string folder = ::testing::TempDir() + "/surf_run_progress_test";
  std::filesystem::remove_all(folder);
  Experiment experiment(smoke("surf"));
  std::ostringstream progress;
  RunRecorderOptions options;
  options.folder = folder;
  options.progress = &progress;
  options.progress_every_s = 1e-9;  // every report prints
  RunRecorder recorder(experiment, options);
  experiment.run(&recorder);
  recorder.checkpoint();
  const std::string summary = recorder.write_summary();
  const std::string lines = progress.str();
  // Both rounds report their reward training, with steps of planned and an ETA.
  EXPECT_NE(lines.find("feedback round 1/2 @ 1000: training the reward model 1/"), std::string::npos) << lines;
  EXPECT_NE(lines.find("feedback round 2/2 @ 2000: training the reward model"), std::string::npos);
  EXPECT_NE(lines.find(", ETA "), std::string::npos);
  // The summary comes last, and is the file's content.
  EXPECT_EQ(lines.substr(lines.size() - summary.size()), summary);
  EXPECT_EQ(read(folder + "/summary.txt"), summary);
  EXPECT_NE(summary.find("== run finished: walker-walk surf seed 12345 (preset smoke), 3000 steps"), std::string::npos)
      << summary;
  EXPECT_NE(summary.find("final evaluation"), std::string::npos);
  EXPECT_NE(summary.find("at step 3000 (1 episode)"), std::string::npos) << summary;
  EXPECT_NE(summary.find("feedback          20 queries asked of 20, 20 labelled, in 2 rounds"), std::string::npos)
      << summary;
  EXPECT_NE(summary.find("reward learning"), std::string::npos);
  EXPECT_NE(summary.find("run folder        " + folder), std::string::npos);
  // The split adds up to no more than the wall time.
  const TimeSplit& t = experiment.time_split();
  EXPECT_GT(t.simulation, 0.0);
  EXPECT_GT(t.agent_updates, 0.0);
  EXPECT_GT(t.feedback_rounds, 0.0);
  EXPECT_GT(t.evaluation, 0.0);
  EXPECT_LE(t.simulation + t.agent_updates + t.feedback_rounds + t.evaluation, experiment.wall_seconds() + 1e-6);
  std::filesystem::remove_all(folder);
}

// A resumed run's time split covers its own process, and its summary says so (until 2026-12-24 the split was
// divided by the whole run's wall time, so "other" took every earlier process's time and reward learning read 0).
TEST(RunSummary, AResumedRunsSplitIsOfTheTimeSinceItsResume) {
  RunOutcome o;
  o.config = smoke("surf");
  o.folder = "results/x";
  o.steps = 500000;
  o.wall_seconds = 2400;  // 40 min in all, of which this process's last 1000 s
  o.resumed_at_step = 290097;
  o.process_seconds = 1000;
  o.time.simulation = 100;
  o.time.agent_updates = 500;
  o.time.feedback_rounds = 150;
  o.reward_training_seconds = 100;
  o.teacher_seconds = 20;
  o.time.evaluation = 50;
  const std::string summary = format_run_summary(o);
  EXPECT_NE(summary.find("wall time         40m00s in all; since the resume at step 290097, 16m40s: simulation 1m40s "
                         "(10 %), agent updates 8m20s (50 %), reward learning 1m40s (10 %), waiting for the teacher "
                         "20s (2 %), queries and model scoring 30s (3 %), evaluation 50s (5 %), other 3m20s (20 %)\n"),
            std::string::npos)
      << summary;
  // A run that was never resumed: one process, the same shares of its whole time.
  o.resumed_at_step = 0;
  o.wall_seconds = 1000;
  EXPECT_NE(format_run_summary(o).find("wall time         16m40s: simulation 1m40s (10 %), agent updates"),
            std::string::npos);
}

// The recorder fills those fields: a smoke run stopped at its checkpoint of step 1500 and resumed.
TEST(RunProgress, AResumedRunsSummaryNamesTheStepOfItsResume) {
  const std::string folder = ::testing::TempDir() + "/surf_run_summary_resume_test";
  const ExperimentConfig c = smoke("surf", {"schedule.checkpoint_every=1500"});
  std::ostringstream sink;
  const RunRecorderOptions options = run_and_stop_at_1600(c, folder, sink);
  Experiment experiment(c);
  experiment.load_checkpoint(folder + "/checkpoint");
  RunRecorder recorder(experiment, options);
  experiment.run(&recorder);  // round 2 at step 2000 runs in this process
  const std::string summary = recorder.write_summary();
  EXPECT_NE(summary.find(" in all; since the resume at step 1500, "), std::string::npos) << summary;
  EXPECT_GT(experiment.time_split().feedback_rounds, 0.0);
  std::filesystem::remove_all(folder);
}

// The steps of the "checkpoint @ N" lines of a smoke SURF run (rounds at steps 1000 and 2000) with checkpoints
// every 1500 steps, with or without checkpoint_after_round.
std::vector<int64_t> checkpoint_steps(bool after_round, const std::string& name) {
  const std::string folder = ::testing::TempDir() + "/surf_run_checkpoint_steps_" + name;
  std::filesystem::remove_all(folder);
  Experiment experiment(smoke("surf", {"schedule.checkpoint_every=1500"}));
  std::ostringstream progress;
  RunRecorderOptions options;
  options.folder = folder;
  options.progress = &progress;
  options.progress_every_s = 0;
  options.checkpoint_after_round = after_round;
  RunRecorder recorder(experiment, options);
  experiment.run(&recorder);
  std::vector<int64_t> steps;
  std::istringstream lines(progress.str());
  for (std::string line; std::getline(lines, line);)
    if (line.rfind("checkpoint @ ", 0) == 0) steps.push_back(std::stoll(line.substr(13)));
  std::filesystem::remove_all(folder);
  return steps;
}

TEST(RunProgress, ACheckpointFollowsEveryRoundWhenAsked) {
  // A round runs inside the step at which it is due, so its checkpoint is at the next step boundary.
  EXPECT_EQ(checkpoint_steps(true, "after"), (std::vector<int64_t>{1001, 1500, 2001}));
  EXPECT_EQ(checkpoint_steps(false, "periodic"), (std::vector<int64_t>{1500}));
}

}  // namespace
}  // namespace surf
