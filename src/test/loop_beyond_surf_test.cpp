// The beyond-SURF options in the loop (docs/beyond_surf.md): the yaml keys and the qpa method preset, QPA's
// query pool and uniform sampling with one member, hybrid replay's schedule in a run (split window while
// feedback remains, uniform after the budget and after the reset), RUNE's beta_t, smoke runs of qpa and of
// surf + RUNE + QPA's pool and replay, and the surf_<name> presets of SURF combinations.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "surf/loop/algorithm_configs.h"
#include "surf/loop/experiment.h"
#include "surf/loop/preference_learner.h"
#include "surf/reward/query_sampler.h"

namespace surf {
namespace {

ExperimentConfig smoke(std::vector<std::string> overrides) {
  overrides.push_back("precision=fp32");
  return load_experiment_config(SURF_CONFIG_DEFAULT, "smoke", overrides);
}

TEST(BeyondSurfConfig, OptionsAreOffByDefaultAndQpaIsAPreset) {
  // The paper preset changes nothing: the yaml's defaults block.
  const ExperimentConfig surf = load_experiment_config(SURF_CONFIG_DEFAULT, "paper", {"method=surf"});
  EXPECT_EQ(surf.feedback.pool, 100);
  EXPECT_FALSE(surf.qpa.augmentation || surf.qpa.schedule || surf.qpa.hybrid_replay || surf.rune.bonus);
  // Struct defaults are the yaml's.
  const QpaSettings qpa_defaults;
  const RuneSettings rune_defaults;
  EXPECT_EQ(surf.qpa.crops, qpa_defaults.crops);
  EXPECT_EQ(surf.qpa.update, qpa_defaults.update);
  EXPECT_EQ(surf.qpa.stop_accuracy, qpa_defaults.stop_accuracy);
  EXPECT_EQ(surf.qpa.omega, qpa_defaults.omega);
  EXPECT_EQ(surf.rune.beta0, rune_defaults.beta0);
  EXPECT_EQ(surf.rune.decay, rune_defaults.decay);
  EXPECT_EQ(FeedbackConfig{}.pool, 100);

  const ExperimentConfig qpa = smoke({"method=qpa"});
  EXPECT_EQ(qpa.method, "qpa");
  EXPECT_EQ(qpa.learner_method(), "pebble");
  EXPECT_EQ(qpa.feedback.pool, 10);
  EXPECT_EQ(qpa.feedback.sampler, "uniform");
  EXPECT_EQ(qpa.reward.ensemble, 1);
  EXPECT_TRUE(qpa.qpa.augmentation && qpa.qpa.schedule && qpa.qpa.hybrid_replay);
  EXPECT_EQ(qpa.qpa.omega, 0.5);
  EXPECT_FALSE(qpa.rune.bonus);
  EXPECT_EQ(qpa.sac.lr, smoke({"method=surf"}).sac.lr);  // the task's SAC settings
  EXPECT_EQ(qpa.qpa.update, 40);                            // the smoke preset refines the method preset
  // Overrides refine a preset; the resolved yaml round-trips (and carries the expanded values, not the name only).
  const ExperimentConfig qpa20 = smoke({"method=qpa", "feedback.pool=20"});
  EXPECT_EQ(qpa20.feedback.pool, 20);
  const ExperimentConfig again = parse_resolved_config_text(qpa20.to_yaml(), "test");
  EXPECT_EQ(again.to_yaml(), qpa20.to_yaml());
  EXPECT_EQ(again.feedback.pool, 20);
  EXPECT_TRUE(again.qpa.hybrid_replay);
  // A recorded configuration cannot become a preset by name (its values are not in it), but stays one.
  EXPECT_THROW(with_overrides(surf, {"method=qpa"}), std::invalid_argument);
  EXPECT_EQ(with_overrides(qpa20, {"feedback.pool=30"}).feedback.pool, 30);
  EXPECT_EQ(with_overrides(qpa20, {"method=surf", "surf.tda=false"}).method, "surf");
}

// pebble_qpa_nostop / pebble_ppe_nostop: qpa / ppe with the reward rounds' early stop off (qpa.stop_accuracy 0),
// nothing else; the reward update they configure runs every planned step.
TEST(BeyondSurfConfig, NoStopPresetsAreQpaAndPpeWithoutTheEarlyStop) {
  for (const std::string base : {"qpa", "ppe"}) {
    const ExperimentConfig nostop = smoke({"method=pebble_" + base + "_nostop"});
    EXPECT_EQ(nostop.learner_method(), "pebble");
    EXPECT_EQ(nostop.qpa.stop_accuracy, 0.0);
    ExperimentConfig renamed = nostop;
    renamed.method = base;
    renamed.qpa.stop_accuracy = smoke({"method=" + base}).qpa.stop_accuracy;
    EXPECT_EQ(renamed.to_yaml(), smoke({"method=" + base}).to_yaml()) << base << "_nostop is more than the stop";
    EXPECT_EQ(surf_update_config(nostop, segment_geometry(nostop)).stop_accuracy, 0.0);
  }
  EXPECT_THROW(smoke({"method=qpa", "qpa.stop_accuracy=-0.1"}), std::invalid_argument);
  EXPECT_THROW(smoke({"method=qpa", "qpa.stop_accuracy=1.5"}), std::invalid_argument);
}

// pebble_qpa_gap: qpa asking the largest predicted gaps (feedback.sampler gap), nothing else; one member is enough.
TEST(BeyondSurfConfig, GapPresetIsQpaWithTheGapSampler) {
  const ExperimentConfig gap = smoke({"method=pebble_qpa_gap"});
  EXPECT_EQ(gap.learner_method(), "pebble");
  EXPECT_EQ(gap.feedback.sampler, "gap");
  EXPECT_EQ(gap.reward.ensemble, 1);
  ExperimentConfig renamed = gap;
  renamed.method = "qpa";
  renamed.feedback.sampler = "uniform";
  EXPECT_EQ(renamed.to_yaml(), smoke({"method=qpa"}).to_yaml()) << "pebble_qpa_gap is more than the sampler";
  EXPECT_NO_THROW(smoke({"method=pebble", "feedback.sampler=gap", "reward.ensemble=1"}));
  EXPECT_THROW(smoke({"method=pebble", "feedback.sampler=disagreement", "reward.ensemble=1"}), std::invalid_argument);
}

// SURF combinations as presets (methods.surf_qpa, surf_ppe): the name says the learner, the values are the
// documented options on method surf, and a run of the preset is the run of those options.
TEST(BeyondSurfConfig, SurfCombinationPresetsAreSurfWithTheirOptions) {
  EXPECT_TRUE(is_method_preset_name("surf_qpa") && is_method_preset_name("pebble_x1") && is_method_preset_name("qpa"));
  for (const char* bad : {"surf_", "surf_QPA", "qpa_surf", "surfqpa", "surf-qpa", "sac_x"})
    EXPECT_FALSE(is_method_preset_name(bad)) << bad;
  const ExperimentConfig combo = smoke({"method=surf_qpa"});
  EXPECT_EQ(combo.learner_method(), "surf");
  const ExperimentConfig options = smoke({"method=surf", "feedback.pool=10", "feedback.sampler=uniform",
                                          "qpa.hybrid_replay=true", "qpa.omega=0.5"});
  ExperimentConfig renamed = combo;
  renamed.method = "surf";
  EXPECT_EQ(renamed.to_yaml(), options.to_yaml()) << "surf_qpa is more than its documented options";
  const ExperimentConfig ppe = smoke({"method=surf_ppe"});
  EXPECT_EQ(ppe.learner_method(), "surf");
  EXPECT_TRUE(ppe.ppe.morse && ppe.ppe.ext && ppe.ppe.mdq && ppe.qpa.hybrid_replay);
  EXPECT_EQ(ppe.reward.ensemble, smoke({"method=surf"}).reward.ensemble);  // SURF's members, not QPA's one
  // A resolved config.yaml says the learner without the methods table.
  EXPECT_EQ(parse_resolved_config_text(combo.to_yaml(), "test").learner_method(), "surf");
  try {
    smoke({"method=surf_nope"});
    ADD_FAILURE() << "an undefined preset was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("methods.surf_nope"), std::string::npos) << e.what();
  }
  EXPECT_THROW(smoke({"method=qpa_surf"}), std::invalid_argument);

  // The same seed: the preset's run is the options' run, and its learner stores SURF's margins.
  struct Evaluations : ExperimentObserver {
    std::vector<double> means;
    void on_evaluation(const EvaluationSummary& e) override { means.push_back(e.mean_return); }
  };
  auto returns = [](const ExperimentConfig& c, int* margin) {
    Experiment experiment(c);
    Evaluations r;
    experiment.run(&r);
    *margin = experiment.in_process_learner()->segment().margin;
    return r.means;
  };
  int m1 = -1, m2 = -1;
  const std::vector<double> a = returns(combo, &m1), b = returns(options, &m2);
  ASSERT_FALSE(a.empty());
  EXPECT_EQ(a, b);
  EXPECT_EQ(m1, combo.surf.window);
  EXPECT_GT(m1, 0);
}

TEST(BeyondSurfConfig, BadCombinationsAreNamedErrors) {
  auto message = [](std::vector<std::string> overrides) {
    try {
      smoke(overrides);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message({"method=ppo"}).find("sac, pebble, surf, qpa"), std::string::npos);
  EXPECT_NE(message({"method=pebble", "reward.ensemble=1"}).find("needs reward.ensemble >= 2"), std::string::npos);
  EXPECT_NE(message({"method=qpa", "feedback.sampler=disagreement"}).find("needs reward.ensemble >= 2"),
            std::string::npos);
  EXPECT_NE(message({"method=surf", "qpa.augmentation=true"}).find("surf.tda"), std::string::npos);
  EXPECT_NE(message({"method=qpa", "rune.bonus=true"}).find("rune.bonus"), std::string::npos);
  EXPECT_NE(message({"method=sac", "rune.bonus=true"}).find("rune.bonus"), std::string::npos);
  EXPECT_NE(message({"feedback.pool=0"}).find("feedback.pool"), std::string::npos);
  EXPECT_NE(message({"qpa.omega=1"}).find("qpa.omega"), std::string::npos);
  EXPECT_NE(message({"qpa.typo=1"}).find("unknown key 'qpa.typo'"), std::string::npos);
  EXPECT_EQ(message({"method=surf", "surf.tda=false", "qpa.augmentation=true"}), "no error");
  EXPECT_EQ(message({"method=qpa", "feedback.sampler=entropy"}), "no error");  // entropy works with one member
}

TEST(BeyondSurfConfig, RuneWeightDecaysExponentiallyWithTheGlobalStep) {
  const RuneSettings r;  // beta0 0.05, rho 1e-5
  EXPECT_DOUBLE_EQ(r.beta(0), 0.05);
  EXPECT_NEAR(r.beta(10000), 0.0452, 5e-5);
  EXPECT_NEAR(r.beta(100000), 0.0184, 5e-5);
  EXPECT_NEAR(r.beta(500000), 3.4e-4, 5e-6);
  EXPECT_NEAR(r.beta(123456), 0.05 * std::pow(1 - 1e-5, 123456), 1e-15);
  EXPECT_LT(r.beta(200001), r.beta(200000));
}

TEST(QpaPool, HoldsExactlyTheLastNCompleteEpisodesAndNeverTheCurrentOne) {
  const ExperimentConfig config = smoke({"method=qpa", "feedback.pool=3"});
  PreferenceLearner learner(config, 2, 1, 100, 7);
  ASSERT_EQ(learner.episodes().max_episodes(), 3);
  const Eigen::VectorXf action = Eigen::VectorXf::Zero(1);
  // Episodes e = 0..6 of 60 + e steps; every step's first feature says its episode.
  for (int e = 0; e < 7; ++e)
    for (int t = 0; t < 60 + e; ++t) learner.add_step(Eigen::VectorXf::Constant(2, float(e)), action, 0.0f, t == 59 + e);
  for (int t = 0; t < 80; ++t) learner.add_step(Eigen::VectorXf::Constant(2, 99.0f), action, 0.0f, false);
  const reward::EpisodeStore& pool = learner.episodes();
  ASSERT_EQ(pool.num_episodes(), 3);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(pool.episode_length(i), 64 + i);  // episodes 4, 5, 6
  Rng rng(3);
  const reward::SegmentPairs pairs = pool.sample_pairs(2000, 50, rng);
  std::set<int> seen;
  for (int64_t r = 0; r < pairs.first.rows(); ++r) seen.insert(int(pairs.first(r, 0)));
  for (int64_t r = 0; r < pairs.second.rows(); ++r) seen.insert(int(pairs.second(r, 0)));
  EXPECT_EQ(seen, (std::set<int>{4, 5, 6}));  // never 0..3, never the in-progress 99
}

TEST(QpaPool, UniformEveryRoundWithOneMember) {
  const ExperimentConfig config = smoke({"method=qpa"});
  PreferenceLearner learner(config, 2, 1, 100, 7);
  EXPECT_EQ(learner.ensemble().size(), 1);
  const Eigen::VectorXf action = Eigen::VectorXf::Zero(1);
  for (int t = 0; t < 300; ++t) learner.add_step(Eigen::VectorXf::Constant(2, float(t)), action, 0.0f, t % 100 == 99);
  // A later round (first_round false) draws exactly the store's uniform pairs: M candidates, no selection.
  reward::QuerySamplingConfig sampling;
  sampling.scheme = reward::parse_query_scheme(config.feedback.sampler);
  sampling.segment_length = learner.segment().stored_steps();
  Rng a(5), b(5);
  const reward::SegmentPairs queries =
      reward::sample_queries(learner.episodes(), learner.ensemble(), learner.labelled(), sampling, 10, false, a);
  const reward::SegmentPairs direct = learner.episodes().sample_pairs(10, 50, b);
  EXPECT_EQ(queries.first, direct.first);
  EXPECT_EQ(queries.second, direct.second);
}

// Records, at every training update of a run, the options the experiment used.
struct OptionsRecorder : ExperimentObserver {
  Experiment* experiment = nullptr;
  std::vector<int64_t> steps, windows;
  std::vector<float> weights;
  std::vector<int> feedback;
  void on_step(int64_t step, const rl::SacUpdateStats* update) override {
    // From after the first round's step (whose updates follow the reset: update_options(true)).
    if (!update || step <= experiment->config().schedule.seed_steps + experiment->config().schedule.unsup_steps)
      return;
    const rl::SacUpdateOptions o = experiment->update_options(false);
    steps.push_back(step);
    windows.push_back(o.recent_steps);
    weights.push_back(o.bonus_weight);
    feedback.push_back(experiment->total_feedback());
  }
};

TEST(BeyondSurfRun, QpaSmokeRunUsesHybridReplayUntilTheBudgetIsSpent) {
  Experiment experiment(smoke({"method=qpa"}));
  OptionsRecorder r;
  r.experiment = &experiment;
  experiment.run(&r);
  PreferenceLearner* learner = experiment.in_process_learner();
  ASSERT_NE(learner, nullptr);
  EXPECT_EQ(learner->ensemble().size(), 1);
  EXPECT_EQ(learner->labelled().length(), 50);
  EXPECT_EQ(learner->labelled().size(), 20);
  EXPECT_EQ(learner->episodes().max_episodes(), 10);
  ASSERT_FALSE(r.steps.empty());
  int hybrid = 0;
  for (size_t i = 0; i < r.steps.size(); ++i) {
    // Rounds at 1000 and 2000 (budget 20): hybrid for steps 1001 .. 1999 with n = 1 complete walker episode.
    const bool during = r.steps[i] > 1000 && r.steps[i] < 2000;
    EXPECT_EQ(r.windows[i], during ? 1000 : 0) << "step " << r.steps[i];
    EXPECT_EQ(r.weights[i], 0.0f);
    hybrid += during;
  }
  EXPECT_EQ(hybrid, 999);
  // The updates after the reset at the first round sample uniformly.
  EXPECT_EQ(experiment.update_options(true).recent_steps, 0);
  EXPECT_EQ(experiment.agent().last_batch().size(), 64);  // back to B uniform rows
}

TEST(BeyondSurfRun, SurfWithRuneAndQpaPoolAndReplayCompletes) {
  Experiment experiment(smoke({"method=surf", "rune.bonus=true", "feedback.pool=10", "qpa.hybrid_replay=true"}));
  OptionsRecorder r;
  r.experiment = &experiment;
  experiment.run(&r);
  ASSERT_FALSE(r.steps.empty());
  for (size_t i = 0; i < r.steps.size(); ++i)
    EXPECT_FLOAT_EQ(r.weights[i], float(experiment.config().rune.beta(r.steps[i])));
  const rl::ReplayBuffer& replay = experiment.replay();
  ASSERT_TRUE(replay.has_bonus());
  // After the last relabel the bonus column is the members' std of r_hat over the whole buffer.
  PreferenceLearner* learner = experiment.in_process_learner();
  ASSERT_NE(learner, nullptr);
  const int64_t rows = 2000;  // relabelled at the last round (step 2000); later rows were written at insertion
  nn::Matrix features(rows, replay.obs_dim() + replay.action_dim());
  features.leftCols(replay.obs_dim()) = replay.observations().topRows(rows);
  features.rightCols(replay.action_dim()) = replay.actions().topRows(rows);
  Eigen::VectorXf mean, spread;
  learner->ensemble().predict_mean_std(features, mean, spread);
  double largest = 0.0;
  for (int64_t i = 0; i < rows; ++i) {
    ASSERT_NEAR(replay.bonuses()(i, 0), spread(i), 1e-6) << i;
    ASSERT_EQ(replay.rewards()(i, 0), mean(i)) << i;
    largest = std::max(largest, double(spread(i)));
  }
  EXPECT_GT(largest, 0.0);
  EXPECT_LE(largest, 1.0);
}

}  // namespace
}  // namespace surf
