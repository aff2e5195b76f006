// A physics divergence through a whole in-process SURF smoke run: the diverged episode is shorter than a
// query segment, stays in the reward learner's episode store, and the later query rounds still run (before
// the fix every round after it threw "an episode of 21 steps is too short").
#include "surf/loop/experiment.h"
#include "surf/tasks/task.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "test/diverging_task.h"

namespace surf {
namespace {

struct Recorder : ExperimentObserver {
  std::vector<EpisodeSummary> episodes;
  std::vector<int64_t> round_steps;
  std::vector<FeedbackRoundStats> rounds;
  std::vector<double> eval_means;
  void on_episode(const EpisodeSummary& e) override { episodes.push_back(e); }
  void on_feedback_round(int64_t step, const FeedbackRoundStats& r) override {
    round_steps.push_back(step);
    rounds.push_back(r);
  }
  void on_evaluation(const EvaluationSummary& e) override { eval_means.push_back(e.mean_return); }
};

TEST(ExperimentDivergence, AnEpisodeShorterThanASegmentDoesNotBreakLaterRounds) {
  const ExperimentConfig config =
      load_experiment_config(SURF_CONFIG_DEFAULT, "smoke", {"method=surf", "precision=fp32", "steps=2001"});
  ExperimentParts parts;
  // Episode 1 (steps 1000..) diverges at its step 20: 21 steps, shorter than the 60-step SURF segment. It is
  // stored before the round at step 2000, which cuts its queries from the store. Episode 2 diverges at step 3.
  auto task = std::make_unique<DivergingTask>(make_task(config.task), std::map<int, int>{{1, 20}, {2, 3}});
  DivergingTask* diverging = task.get();
  parts.task = std::move(task);
  // Evaluations on their own task object, so the divergence schedule (by reset count) is the training episodes'.
  parts.eval_task = make_task(config.task);
  Experiment experiment(config, std::move(parts));
  Recorder r;
  ASSERT_NO_THROW(experiment.run(&r));

  EXPECT_EQ(diverging->forced_divergences(), 2);
  ASSERT_GE(r.episodes.size(), 3u);
  EXPECT_FALSE(r.episodes[0].diverged);
  EXPECT_TRUE(r.episodes[1].diverged);
  EXPECT_EQ(r.episodes[1].step - r.episodes[0].step, 21);
  EXPECT_TRUE(r.episodes[2].diverged);
  EXPECT_EQ(r.episodes[2].step - r.episodes[1].step, 4);

  // Both rounds ran and spent the whole budget; the oracle labelled every query.
  EXPECT_EQ(r.round_steps, (std::vector<int64_t>{1000, 2000}));
  ASSERT_EQ(r.rounds.size(), 2u);
  for (const FeedbackRoundStats& round : r.rounds) {
    EXPECT_EQ(round.asked, 10);
    EXPECT_EQ(round.labelled, 10);
    EXPECT_GE(round.model_accuracy_after, 0.0);
  }
  EXPECT_EQ(experiment.total_feedback(), 20);
  const PreferenceLearner* learner = experiment.in_process_learner();
  ASSERT_NE(learner, nullptr);
  // The short episodes are stored (their steps are real transitions) but no segment came from them.
  const reward::EpisodeStore& store = learner->episodes();
  std::vector<int> lengths;
  for (int i = 0; i < store.num_episodes(); ++i) lengths.push_back(store.episode_length(i));
  ASSERT_GE(lengths.size(), 3u);
  EXPECT_EQ(lengths[1], 21);
  EXPECT_EQ(lengths[2], 4);
  const int segment = learner->labelled().length();
  EXPECT_LT(store.sampleable_episodes(segment), store.num_episodes());
  EXPECT_GT(store.sampleable_episodes(segment), 0);
  for (const double m : r.eval_means) EXPECT_TRUE(std::isfinite(m));
  EXPECT_EQ(experiment.step_count(), 2001);  // just past the second round
}

}  // namespace
}  // namespace surf
