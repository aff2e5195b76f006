// Who answers a pixel run's queries (docs/pixels.md, "Human and outside teachers"): a labeller set on the run
// that gives the perfect teacher's labels ends with the default run's bytes; an opposite teacher trains another
// model; skipped (and EQUAL) answers are not trained on but count against the budget, also across a resume; bad
// replies stop the run with the reason. And PixelQueryBook, the label rules agent_node applies.
#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "surf/loop/experiment.h"
#include "surf/loop/pixel_query_book.h"
#include "surf/loop/run_recorder.h"
#include "run_test_util.h"

namespace surf {
namespace {
using teacher::Preference;
namespace fs = std::filesystem;

// loop_pixel_pebble_test's tiny run: sessions of 10 queries at steps 500 and 600, budget 20.
ExperimentConfig tiny_config(const std::string& method = "pebble", const std::string& teacher = "oracle") {
  return load_experiment_config(
      SURF_CONFIG_DEFAULT, "smoke",
      test::tiny_pixel_preference_overrides(method, 700, 0, {"reward.pebble_epochs=3", "reward.ensemble=2",
                                                             "reward.surf_update=2", "surf.unlabelled_ratio=2",
                                                             "feedback.teacher=" + teacher}));
}

struct RunResult {
  std::string folder, reward_ckpt;
  int total = 0, labelled = 0;
  std::vector<int> rounds_asked;  // pairs per session the labeller saw
};

// Runs `config` to its end (a final checkpoint) with `labeller` (none: the default perfect teacher).
RunResult run(const ExperimentConfig& config, const std::string& name, PixelLabeller labeller) {
  RunResult r;
  r.folder = test::fresh_folder("surf_pixel_labeller_test_", name);
  Experiment experiment(config);
  if (labeller) {
    experiment.set_pixel_labeller([&, labeller](const PixelLabelRequest& q) {
      r.rounds_asked.push_back(static_cast<int>(q.pairs->size()));
      return labeller(q);
    });
  }
  RunRecorder recorder(experiment, test::quiet(r.folder));
  experiment.run(&recorder);
  recorder.checkpoint();
  r.total = experiment.total_feedback();
  r.labelled = experiment.labelled_feedback();
  r.reward_ckpt = test::read_bytes(r.folder + "/checkpoint/reward.ckpt");
  return r;
}

TEST(PixelLabellerTest, ThePerfectTeacherAsALabellerGivesTheDefaultRunBytes) {
  for (const std::string method : {"pebble", "surf"}) {
    const RunResult plain = run(tiny_config(method), method + "_default", nullptr);
    const RunResult hooked = run(tiny_config(method), method + "_oracle", perfect_pixel_labels);
    EXPECT_EQ(hooked.rounds_asked, (std::vector<int>{10, 10})) << method;
    EXPECT_FALSE(plain.reward_ckpt.empty());
    EXPECT_TRUE(plain.reward_ckpt == hooked.reward_ckpt) << method;
    test::expect_same_run(plain.folder, hooked.folder, {"agent.ckpt", "pixel.ckpt", "replay.ckpt"});
    EXPECT_EQ(plain.total, 20);
    EXPECT_EQ(plain.labelled, 20);
    fs::remove_all(plain.folder);
    fs::remove_all(hooked.folder);
  }
}

TEST(PixelLabellerTest, TheOppositeTeacherTrainsAnotherModel) {
  const RunResult plain = run(tiny_config(), "default", nullptr);
  const RunResult opposite = run(tiny_config(), "opposite", [](const PixelLabelRequest& q) {
    std::vector<int> y = perfect_pixel_labels(q);
    for (int& v : y) v = 1 - v;
    return y;
  });
  EXPECT_EQ(opposite.labelled, 20);
  EXPECT_FALSE(plain.reward_ckpt == opposite.reward_ckpt);
  // feedback.csv's teacher_agreement (8th column) is 0: every stored label is against the true-return order.
  const auto rows = test::rows_without_times(opposite.folder + "/feedback.csv");
  ASSERT_EQ(rows.size(), 3u);
  for (size_t i = 1; i < rows.size(); ++i) {
    std::vector<std::string> f;
    std::stringstream row(rows[i]);
    for (std::string x; std::getline(row, x, ',');) f.push_back(x);
    ASSERT_GT(f.size(), 7u);
    EXPECT_EQ(std::stod(f[7]), 0.0) << rows[i];
  }
  fs::remove_all(plain.folder);
  fs::remove_all(opposite.folder);
}

TEST(PixelLabellerTest, ABPrefTeacherLabelsInProcessAndResumesExactly) {
  for (const std::string method : {"pebble", "surf"}) {
    // noisy (beta 1): a Boltzmann choice on the segment sums, so some answers disagree with the perfect teacher.
    const RunResult plain = run(tiny_config(method), method + "_plain", nullptr);
    const RunResult noisy = run(tiny_config(method, "noisy"), method + "_noisy", nullptr);
    EXPECT_EQ(noisy.total, 20) << method;
    EXPECT_EQ(noisy.labelled, 20) << method << ": noisy answers every pair";
    EXPECT_FALSE(plain.reward_ckpt == noisy.reward_ckpt) << method;
    const auto rows = test::rows_without_times(noisy.folder + "/feedback.csv");
    ASSERT_EQ(rows.size(), 3u);
    double agreement = 0;  // teacher_agreement: column 8
    for (size_t r = 1; r < rows.size(); ++r) {
      std::stringstream fields(rows[r]);
      std::string cell;
      for (int c = 0; c < 8; ++c) std::getline(fields, cell, ',');
      agreement += std::stod(cell) / 2;
    }
    EXPECT_LT(agreement, 1.0) << method << ": no noisy answer disagreed with the perfect teacher";
    // The same seed draws the same labels, also across a resume between the sessions (thresholds and draws come
    // from the checkpointed returns and the session number).
    ExperimentConfig c = tiny_config(method, "noisy");
    c.schedule.checkpoint_every = 550;
    const std::string whole = test::fresh_folder("surf_pixel_labeller_test_", method + "_noisy_whole");
    const std::string resumed = test::fresh_folder("surf_pixel_labeller_test_", method + "_noisy_resumed");
    test::run_whole_and_resumed(c, whole, resumed, 580, [](const Experiment& e) { EXPECT_EQ(e.step_count(), 550); });
    test::expect_same_run(whole, resumed, {"agent.ckpt", "pixel.ckpt", "replay.ckpt", "reward.ckpt"});
    EXPECT_TRUE(test::read_bytes(whole + "/checkpoint/reward.ckpt") == noisy.reward_ckpt) << method;
    for (const auto& f : {plain.folder, noisy.folder, whole, resumed}) fs::remove_all(f);
  }
}

TEST(PixelLabellerTest, SkippedAnswersCountAgainstTheBudgetAndSurviveAResume) {
  ExperimentConfig config = tiny_config();
  config.schedule.checkpoint_every = 650;  // after both sessions
  // Every other pair skipped (as agent_node passes SKIP and EQUAL).
  const PixelLabeller half = [](const PixelLabelRequest& q) {
    std::vector<int> y = perfect_pixel_labels(q);
    for (size_t i = 0; i < y.size(); i += 2) y[i] = kPixelNoLabel;
    return y;
  };
  const std::string folder = test::fresh_folder("surf_pixel_labeller_test_", "half");
  {
    Experiment experiment(config);
    experiment.set_pixel_labeller(half);
    RunRecorder recorder(experiment, test::quiet(folder));
    while (experiment.step_count() < 660) experiment.step(&recorder);
    EXPECT_EQ(experiment.total_feedback(), 20);  // the budget is spent: no third session
    EXPECT_EQ(experiment.labelled_feedback(), 10);
    const auto rows = test::rows_without_times(folder + "/feedback.csv");
    ASSERT_EQ(rows.size(), 3u);
    EXPECT_EQ(rows[1].substr(0, 14), "0,500,10,5,10,");
    EXPECT_EQ(rows[2].substr(0, 14), "1,600,10,5,20,");
  }
  Experiment resumed(config);
  resumed.load_checkpoint(folder + "/checkpoint");
  EXPECT_EQ(resumed.step_count(), 650);
  EXPECT_EQ(resumed.total_feedback(), 20);
  EXPECT_EQ(resumed.labelled_feedback(), 10);
  fs::remove_all(folder);
}

TEST(PixelLabellerTest, AllSkippedTrainsNothingAndBadRepliesAreNamed) {
  const RunResult none = run(tiny_config("surf"), "none", [](const PixelLabelRequest& q) {
    return std::vector<int>(q.pairs->size(), kPixelNoLabel);
  });
  EXPECT_EQ(none.total, 20);
  EXPECT_EQ(none.labelled, 0);
  fs::remove_all(none.folder);
  for (const auto& [reply, message] :
       {std::pair<std::vector<int>, std::string>{std::vector<int>(9, 0), "answered 9 of 10 queries"},
        {std::vector<int>(10, 2), "label 2 for query 0"}}) {
    Experiment experiment(tiny_config());
    experiment.set_pixel_labeller([reply = reply](const PixelLabelRequest&) { return reply; });
    try {
      while (!experiment.finished()) experiment.step(nullptr);
      ADD_FAILURE() << "no error for " << message;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
    }
  }
  Experiment sac(load_experiment_config(SURF_CONFIG_DEFAULT, "smoke", {"method=sac", "observation=pixels",
                                                                     "pixels.size=32"}));
  EXPECT_THROW(sac.set_pixel_labeller(perfect_pixel_labels), std::logic_error);
}

TEST(PixelQueryBookTest, TheLabelRulesOfRewardNode) {
  PixelQueryBook book;
  book.open(0, 1, 3);
  EXPECT_EQ(book.open_ids(), (std::vector<uint64_t>{1, 2, 3}));
  EXPECT_EQ(book.check(9, 0, Preference::kFirst), "unknown query id 9");
  EXPECT_EQ(book.check(1, 1, Preference::kFirst), "query 1 belongs to round 0, not 1");
  EXPECT_EQ(book.check(1, 0, Preference::kFirst), "");
  EXPECT_TRUE(book.accept(1, Preference::kFirst));
  EXPECT_EQ(book.check(1, 0, Preference::kFirst), "");  // a resend: acknowledged
  EXPECT_FALSE(book.accept(1, Preference::kFirst));
  EXPECT_NE(book.check(1, 0, Preference::kSecond).find("already has a different stored answer"), std::string::npos);
  EXPECT_EQ(book.pending(), 2);
  EXPECT_THROW(book.close(), std::logic_error);
  EXPECT_THROW(book.open(1, 4, 2), std::logic_error);
  book.accept(2, Preference::kEqual);
  book.accept(3, Preference::kSecond);
  EXPECT_EQ(book.accepted_count(), 4u);
  // EQUAL is no label: the pixel loss has hard labels only.
  EXPECT_EQ(book.close(), (std::vector<int>{0, kPixelNoLabel, 1}));
  EXPECT_EQ(book.check(2, 0, Preference::kEqual), "");  // still a resend of the stored answer
  EXPECT_EQ(book.check(1, 0, Preference::kFirst), "");
  book.open(1, 4, 2);
  EXPECT_THROW(book.open(2, 6, 1), std::logic_error);
  EXPECT_EQ(book.check(4, 1, Preference::kSkip), "");
  book.accept(4, Preference::kSkip);
  book.accept(5, Preference::kFirst);
  EXPECT_EQ(book.close(), (std::vector<int>{kPixelNoLabel, 0}));
  PixelQueryBook later;  // a session whose ids overlap the last one's is a bug, not a teacher's mistake
  later.open(0, 1, 2);
  later.accept(1, Preference::kFirst);
  later.accept(2, Preference::kFirst);
  later.close();
  EXPECT_THROW(later.open(1, 2, 2), std::logic_error);
  later.refuse("why");
  EXPECT_EQ(later.refused_count(), 1u);
  EXPECT_EQ(later.last_refusal(), "why");
}

}  // namespace
}  // namespace surf
