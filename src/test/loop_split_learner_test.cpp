// The seams the ROS graph uses: a feedback round split into begin/complete with the teacher elsewhere, the
// learner's stream seed, and parts injected into Experiment must give exactly the in-process run.
#include <gtest/gtest.h>

#include <deque>
#include <memory>
#include <vector>

#include "surf/loop/experiment.h"
#include "surf/loop/preference_learner.h"
#include "surf/teacher/scripted_teacher.h"

namespace surf {
namespace {

ExperimentConfig smoke(const std::string& method, std::vector<std::string> extra = {}) {
  std::vector<std::string> overrides = {"method=" + method, "precision=fp32"};
  overrides.insert(overrides.end(), extra.begin(), extra.end());
  return load_experiment_config(SURF_CONFIG_DEFAULT, "smoke", overrides);
}

// A few random 200-step episodes with a reward that depends on the observation (so labels are informative).
void feed(PreferenceLearner& learner, int obs_dim, int action_dim, uint64_t seed) {
  Rng rng(seed);
  for (int e = 0; e < 4; ++e)
    for (int t = 0; t < 200; ++t) {
      Eigen::VectorXf obs(obs_dim), action(action_dim);
      for (int i = 0; i < obs_dim; ++i) obs[i] = float(rng.normal());
      for (int i = 0; i < action_dim; ++i) action[i] = float(rng.uniform(-1, 1));
      learner.add_step(obs, action, 0.5f + 0.5f * std::tanh(obs[0]), t == 199);
    }
}

std::vector<float> predictions(PreferenceLearner& learner, int obs_dim, int action_dim) {
  std::vector<float> out;
  Rng rng(77);
  for (int k = 0; k < 20; ++k) {
    Eigen::VectorXf obs(obs_dim), action(action_dim);
    for (int i = 0; i < obs_dim; ++i) obs[i] = float(rng.normal());
    for (int i = 0; i < action_dim; ++i) action[i] = float(rng.uniform(-1, 1));
    out.push_back(learner.predict(obs, action));
  }
  return out;
}

TEST(SplitLearner, BeginCompleteWithAnOutsideTeacherEqualsTheInProcessRound) {
  for (const char* method : {"pebble", "surf"}) {
    const ExperimentConfig config = smoke(method);
    const int obs = 24, act = 6, episode = 200;
    PreferenceLearner a(config, obs, act, episode, 5), b(config, obs, act, episode, 5);
    feed(a, obs, act, 1);
    feed(b, obs, act, 1);
    const std::deque<double> recent = {40.0, 60.0, 55.0};
    for (int round = 0; round < 2; ++round) {
      const FeedbackRoundStats in_process = a.feedback_round(8, recent);

      // The same round with the teacher outside the learner, as the teacher node runs it.
      const reward::SegmentPairs& queries = b.begin_round(8);
      EXPECT_TRUE(b.round_open());
      EXPECT_THROW(b.begin_round(8), std::invalid_argument);
      ASSERT_EQ(queries.origins.size(), size_t(queries.size()));
      teacher::TeacherConfig t = teacher::teacher_preset(config.feedback.teacher);
      t.segment = b.segment();
      t.episode_length = episode;
      teacher::ScriptedTeacher outside(t);
      outside.update_thresholds(std::vector<double>(recent.begin(), recent.end()), round == 0);
      Rng teacher_rng(teacher::teacher_round_seed(config.seed, round));
      const auto answers = outside.label(queries.reward_first, queries.reward_second, teacher_rng);
      EXPECT_THROW(b.complete_round({answers.begin(), answers.end() - 1}), std::invalid_argument);
      const FeedbackRoundStats split = b.complete_round(answers);
      EXPECT_FALSE(b.round_open());

      EXPECT_EQ(split.asked, in_process.asked) << method;
      EXPECT_EQ(split.labelled, in_process.labelled) << method;
      EXPECT_EQ(split.unlabelled_pairs, in_process.unlabelled_pairs) << method;
      EXPECT_EQ(split.update.steps, in_process.update.steps) << method;
    }
    EXPECT_EQ(predictions(a, obs, act), predictions(b, obs, act)) << method;
    EXPECT_THROW(b.complete_round({}), std::invalid_argument);  // no round open
  }
}

TEST(SplitLearner, TeacherRoundSeedsDifferAcrossRoundsAndSeeds) {
  EXPECT_EQ(teacher::teacher_round_seed(3, 1), teacher::teacher_round_seed(3, 1));
  EXPECT_NE(teacher::teacher_round_seed(3, 1), teacher::teacher_round_seed(3, 2));
  EXPECT_NE(teacher::teacher_round_seed(3, 1), teacher::teacher_round_seed(4, 1));
  EXPECT_THROW(teacher::teacher_round_seed(3, -1), std::invalid_argument);
}

struct Evaluations : ExperimentObserver {
  std::vector<double> means;
  int transitions = 0;
  void on_evaluation(const EvaluationSummary& e) override { means.push_back(e.mean_return); }
  void on_transition(const TransitionRecord& t) override {
    EXPECT_EQ(t.step, transitions);
    ++transitions;
  }
};

TEST(SplitLearner, InjectedPartsWithTheStreamSeedReproduceTheDefaultRun) {
  const ExperimentConfig config = smoke("surf", {"steps=2000"});
  Evaluations default_run, injected_run;
  Experiment(config).run(&default_run);

  ExperimentParts parts;
  parts.task = make_task(config.task);
  parts.eval_task = make_task(config.task);
  const TaskSpec spec = parts.task->spec();
  parts.learner = std::make_unique<PreferenceLearner>(config, spec.obs_dim, spec.action_dim, spec.episode_length,
                                                      learner_stream_seed(config.seed));
  Experiment(config, std::move(parts)).run(&injected_run);

  ASSERT_EQ(default_run.means.size(), 2u);
  EXPECT_EQ(default_run.means, injected_run.means);
  EXPECT_EQ(injected_run.transitions, 2000);

  ExperimentParts wrong;
  wrong.task = make_task("cheetah-run");
  EXPECT_THROW(Experiment(config, std::move(wrong)), std::invalid_argument);
}

}  // namespace
}  // namespace surf
