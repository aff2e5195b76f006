// PPE wired into the loop (docs/ppe.md §6): the ppe.* keys and the ppe method preset (QPA + PPE), named errors,
// a method ppe smoke run whose collected actions are EXT's and stay within its KL bound of the actor, MDQ's
// kappa split in the second round, the Morse training schedule, SURF + PPE, and the refusal of EXT by a
// learner without a Morse network.
#include <gtest/gtest.h>

#include <cmath>

#include "surf/loop/experiment.h"
#include "surf/loop/preference_learner.h"
#include "surf/loop/proximal_behaviour.h"
#include "surf/reward/mixture_query.h"

namespace surf {
namespace {

ExperimentConfig smoke(std::vector<std::string> overrides) {
  overrides.push_back("precision=fp32");
  return load_experiment_config(SURF_CONFIG_DEFAULT, "smoke", overrides);
}

std::string config_error(std::vector<std::string> overrides) {
  try {
    smoke(overrides);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "no error";
}

TEST(PpeConfig, OffByDefaultStructDefaultsAreTheYamlsAndPpeIsQpaPlusPpe) {
  const ExperimentConfig paper = load_experiment_config(SURF_CONFIG_DEFAULT, "paper", {"method=surf"});
  const PpeSettings d;
  EXPECT_FALSE(paper.ppe.morse || paper.ppe.ext || paper.ppe.mdq);
  EXPECT_EQ(paper.ppe.iterations, d.iterations);
  EXPECT_EQ(paper.ppe.lambda, d.lambda);
  EXPECT_EQ(paper.ppe.uniform_actions, d.uniform_actions);
  EXPECT_EQ(paper.ppe.batch, d.batch);
  EXPECT_EQ(paper.ppe.lr, d.lr);
  EXPECT_EQ(paper.ppe.hidden, d.hidden);
  EXPECT_EQ(paper.ppe.epsilon, d.epsilon);
  EXPECT_TRUE(paper.ppe.ext_after_budget && d.ext_after_budget);
  EXPECT_EQ(paper.ppe.kappa, d.kappa);
  EXPECT_EQ(paper.ppe.candidates, d.candidates);
  EXPECT_EQ(d.iterations, 200);
  EXPECT_EQ(d.epsilon, 0.01);
  EXPECT_EQ(d.kappa, 0.5);

  const ExperimentConfig ppe = load_experiment_config(SURF_CONFIG_DEFAULT, "paper", {"method=ppe"});
  const ExperimentConfig qpa = load_experiment_config(SURF_CONFIG_DEFAULT, "paper", {"method=qpa"});
  EXPECT_EQ(ppe.learner_method(), "pebble");
  EXPECT_TRUE(ppe.ppe.morse && ppe.ppe.ext && ppe.ppe.mdq);
  // Everything but the method name and the three switches is QPA's.
  ExperimentConfig as_qpa = ppe;
  as_qpa.method = "qpa";
  as_qpa.ppe = PpeSettings();
  EXPECT_EQ(as_qpa.to_yaml(), qpa.to_yaml());
  // The resolved yaml round-trips with the expanded values.
  const ExperimentConfig again = parse_resolved_config_text(ppe.to_yaml(), "test");
  EXPECT_EQ(again.to_yaml(), ppe.to_yaml());
  // SURF + PPE through the options.
  const ExperimentConfig surf_ppe = smoke({"method=surf", "ppe.morse=true", "ppe.ext=true", "ppe.mdq=true"});
  EXPECT_EQ(surf_ppe.learner_method(), "surf");
  EXPECT_TRUE(surf_ppe.ppe.ext);
}

TEST(PpeConfig, InvalidCombinationsAreNamedErrors) {
  EXPECT_NE(config_error({"method=surf", "ppe.ext=true"}).find("ppe.ext"), std::string::npos);
  EXPECT_NE(config_error({"method=surf", "ppe.ext=true"}).find("needs ppe.morse"), std::string::npos);
  EXPECT_NE(config_error({"method=pebble", "ppe.mdq=true"}).find("needs ppe.morse"), std::string::npos);
  EXPECT_NE(config_error({"method=sac", "ppe.morse=true"}).find("ppe.morse needs labelled pairs"), std::string::npos);
  EXPECT_NE(config_error({"method=ppe", "ppe.kappa=1.5"}).find("ppe.kappa"), std::string::npos);
  EXPECT_NE(config_error({"method=ppe", "ppe.epsilon=0"}).find("ppe.epsilon"), std::string::npos);
  EXPECT_NE(config_error({"method=ppe", "ppe.candidates=1"}).find("ppe.candidates"), std::string::npos);
  EXPECT_NE(config_error({"method=ppe", "ppe.typo=1"}).find("unknown key 'ppe.typo'"), std::string::npos);
}

// Checks each collected action against EXT's last step: the action it executed, and KL(pi_E || pi_T) <= eps.
struct ExtWatcher : ExperimentObserver {
  explicit ExtWatcher(Experiment& e) : experiment(e) {}
  void on_transition(const TransitionRecord& t) override {
    if (!active_when_acting) return;
    const rl::BehaviourActions& last = experiment.behaviour()->last();
    ++ext_steps;
    first_ext_step = first_ext_step < 0 ? t.step : first_ext_step;
    last_ext_step = t.step;
    const Eigen::VectorXf executed = last.action.row(0).transpose();
    if (!(executed.array() == t.action->array()).all()) ++mismatched;
    const double kl = rl::same_covariance_kl(last.behaviour_mean, last.target_mean, last.std)(0);
    const double eps = experiment.behaviour()->ext().epsilon;
    max_kl = std::max(max_kl, kl);
    if (kl > eps * (1 + 2e-3)) ++over_bound;
    shifted += last.shifted[0] ? 1 : 0;
  }
  void on_feedback_round(int64_t step, const FeedbackRoundStats& round) override {
    round_steps.push_back(step);
    out_of_distribution.push_back(experiment.in_process_learner()->coverage()->last_out_of_distribution());
    asked.push_back(round.asked);
  }
  // The next step's action is chosen with the network installed by now.
  void on_step_end(int64_t) override { active_when_acting = experiment.collects_with_ext(); }

  Experiment& experiment;
  bool active_when_acting = false;
  int64_t ext_steps = 0, first_ext_step = -1, last_ext_step = -1, mismatched = 0, over_bound = 0, shifted = 0;
  double max_kl = 0;
  std::vector<int> out_of_distribution, asked;
  std::vector<int64_t> round_steps;
};

TEST(PpeRun, PpeSmokeRunCollectsWithExtWithinTheKlBoundAndSplitsMdqQueries) {
  const ExperimentConfig config = smoke({"method=ppe"});
  Experiment experiment(config);
  ASSERT_NE(experiment.behaviour(), nullptr);
  ExtWatcher watcher(experiment);
  experiment.run(&watcher);

  // EXT from the step after the first round (the first Morse fit, the end of pre-training) to the end.
  const int64_t first_round = config.schedule.seed_steps + config.schedule.unsup_steps;
  EXPECT_EQ(watcher.first_ext_step, first_round + 1);
  EXPECT_EQ(watcher.ext_steps, config.steps - first_round - 1);
  EXPECT_EQ(watcher.mismatched, 0);
  EXPECT_EQ(watcher.over_bound, 0) << "max KL " << watcher.max_kl;
  EXPECT_GT(watcher.max_kl, 0.5 * config.ppe.epsilon);  // the steps do move the actor's mean
  EXPECT_GT(watcher.shifted, watcher.ext_steps / 2);

  // The Morse net trains after each round's reward update, ppe.iterations steps each.
  const PpeCoverage* coverage = experiment.in_process_learner()->coverage();
  ASSERT_NE(coverage, nullptr);
  ASSERT_EQ(watcher.asked.size(), 2u);
  EXPECT_EQ(coverage->morse().iterations_trained(), 2 * config.ppe.iterations);
  // First round: the base (uniform) sampler; second: MDQ with floor(kappa b) uncovered pairs.
  EXPECT_EQ(watcher.out_of_distribution[0], -1);
  EXPECT_EQ(watcher.out_of_distribution[1], reward::out_of_distribution_pairs(config.ppe.kappa, watcher.asked[1]));
  EXPECT_EQ(watcher.out_of_distribution[1], 5);
}

// ppe.ext_after_budget = false: EXT collects from the first Morse fit until the round that spends the budget,
// the actor's own samples after it. The default (true) keeps EXT to the run's end (the test above).
TEST(PpeRun, ExtStopsWhenTheBudgetIsSpentWithoutExtAfterBudget) {
  const ExperimentConfig config = smoke({"method=ppe", "ppe.ext_after_budget=false"});
  Experiment experiment(config);
  ExtWatcher watcher(experiment);
  experiment.run(&watcher);
  ASSERT_EQ(watcher.round_steps.size(), 2u);  // smoke: 2 rounds of 10, the budget of 20 spent by the second
  const int64_t first_round = config.schedule.seed_steps + config.schedule.unsup_steps;
  EXPECT_EQ(watcher.first_ext_step, first_round + 1);
  EXPECT_EQ(watcher.last_ext_step, watcher.round_steps[1]);  // the step whose learning block ran the last round
  EXPECT_EQ(watcher.ext_steps, watcher.round_steps[1] - first_round);
  EXPECT_LT(watcher.last_ext_step, config.steps);
  EXPECT_EQ(watcher.mismatched, 0);
  EXPECT_EQ(watcher.over_bound, 0);
  EXPECT_EQ(experiment.total_feedback(), config.feedback.budget);
}

TEST(PpeRun, KappaSetsTheSplitAndSurfComposesWithPpe) {
  Experiment experiment(smoke({"method=surf", "ppe.morse=true", "ppe.mdq=true", "ppe.ext=true", "ppe.kappa=0.3"}));
  ExtWatcher watcher(experiment);
  experiment.run(&watcher);
  ASSERT_EQ(watcher.out_of_distribution.size(), 2u);
  EXPECT_EQ(watcher.out_of_distribution[1], 3);  // floor(0.3 * 10)
  EXPECT_GT(watcher.ext_steps, 0);
  EXPECT_EQ(watcher.over_bound, 0);
  // The Morse net trains on labelled pairs only: SURF's stored steps (60 per segment) of 20 labelled pairs.
  EXPECT_EQ(reward::MorseNetwork::labelled_steps(experiment.in_process_learner()->labelled()).rows(),
            20 * 2 * 60);
}

// A learner without a Morse network, as the ROS agent's remote learner is.
struct NoCoverageLearner : RewardLearning {
  void add_step(const Eigen::VectorXf&, const Eigen::VectorXf&, float, bool) override {}
  FeedbackRoundStats feedback_round(int, const std::deque<double>&) override { return {}; }
  float predict(const Eigen::VectorXf&, const Eigen::VectorXf&) override { return 0; }
  void relabel(rl::ReplayBuffer&) override {}
  int rounds() const override { return 0; }
  int total_feedback() const override { return 0; }
  int labelled_feedback() const override { return 0; }
  void save(const std::string&) const override {}
};

TEST(PpeRun, ExtIsRefusedByALearnerWithoutAMorseNetwork) {
  for (const char* ext : {"ppe.ext=true", "ppe.ext=false"}) {
    ExperimentParts parts;
    parts.learner = std::make_unique<NoCoverageLearner>();
    std::string message = "no error";
    try {
      Experiment experiment(smoke({"method=ppe", ext}), std::move(parts));
    } catch (const std::exception& e) {
      message = e.what();
    }
    if (std::string(ext) == "ppe.ext=true")
      EXPECT_NE(message.find("this learner provides none"), std::string::npos) << message;
    else
      EXPECT_EQ(message, "no error");  // MDQ and Morse training live in the learner
  }
}

}  // namespace
}  // namespace surf
