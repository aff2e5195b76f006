// The in-process experiment: the schedule of spec §1 (rounds, budget truncation, update counts, evaluations),
// a smoke run of each method, fixed-seed determinism in fp32, and the states transitions carry.
#include "surf/loop/experiment.h"
#include "surf/loop/feedback_plan.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

namespace surf {
namespace {

// Min and max of the replay buffer's rewards (a plain loop: GCC 12 warns falsely inside Eigen's AVX-512 reductions).
std::pair<float, float> reward_range(const rl::ReplayBuffer& buffer) {
  const auto r = buffer.rewards();
  const auto [lo, hi] = std::minmax_element(r.data(), r.data() + r.size());
  return {*lo, *hi};
}

ExperimentConfig small_config(const std::string& method, std::vector<std::string> extra = {}) {
  std::vector<std::string> overrides = {"method=" + method, "precision=fp32"};
  overrides.insert(overrides.end(), extra.begin(), extra.end());
  return load_experiment_config(SURF_CONFIG_DEFAULT, "smoke", overrides);
}

struct Recorder : ExperimentObserver {
  std::vector<int64_t> round_steps, eval_steps;
  std::vector<int> asked, labelled;
  std::vector<double> eval_means;
  int episodes = 0, updates = 0;
  void on_episode(const EpisodeSummary&) override { ++episodes; }
  void on_evaluation(const EvaluationSummary& e) override {
    eval_steps.push_back(e.step);
    eval_means.push_back(e.mean_return);
  }
  std::vector<FeedbackRoundStats> rounds;
  void on_feedback_round(int64_t step, const FeedbackRoundStats& r) override {
    rounds.push_back(r);
    round_steps.push_back(step);
    asked.push_back(r.asked);
    labelled.push_back(r.labelled);
  }
  void on_step(int64_t, const rl::SacUpdateStats* u) override { updates += u ? 1 : 0; }
};

TEST(Experiment, ScheduleFollowsTheReference) {
  // seed 200 + pre-training 800 -> first round at 1000; then every 500 steps until 25 queries are asked.
  Experiment experiment(small_config("pebble", {"feedback.budget=25", "feedback.interval=500", "steps=3000"}));
  Recorder r;
  EXPECT_EQ(experiment.next_feedback_step(), 1000);
  experiment.run(&r);
  EXPECT_EQ(r.round_steps, (std::vector<int64_t>{1000, 1500, 2000}));
  EXPECT_EQ(r.asked, (std::vector<int>{10, 10, 5}));  // the last round is truncated to the budget
  // The plan a replaying reward_node follows is the same schedule.
  std::vector<int64_t> planned_steps;
  std::vector<int> planned_queries;
  for (const PlannedRound& p : planned_feedback_rounds(experiment.config())) {
    planned_steps.push_back(p.step);
    planned_queries.push_back(p.max_queries);
  }
  EXPECT_EQ(planned_steps, r.round_steps);
  EXPECT_EQ(planned_queries, r.asked);
  EXPECT_EQ(r.labelled, (std::vector<int>{10, 10, 5}));  // the oracle labels everything
  EXPECT_EQ(experiment.total_feedback(), 25);
  EXPECT_EQ(experiment.next_feedback_step(), -1);
  // SAC updates: pre-training at steps 201..999, 100 after the critic reset at 1000, one per step 1001..2999.
  EXPECT_EQ(experiment.agent().updates(), 799 + 100 + 1999);
  EXPECT_EQ(r.eval_steps, (std::vector<int64_t>{1000, 2000, 3000}));
  EXPECT_EQ(r.episodes, 3);  // 1000-step episodes
  EXPECT_EQ(experiment.replay().size(), 3000);
}

TEST(FeedbackPlan, StopsAtTheEndOfTheStepsOrOfTheBudget) {
  auto steps_of = [](const ExperimentConfig& c) {
    std::vector<int64_t> steps;
    for (const PlannedRound& p : planned_feedback_rounds(c)) steps.push_back(p.step);
    return steps;
  };
  // Budget for 10 rounds, but the run ends first: no round at step 2000 of a 2000-step run.
  EXPECT_EQ(steps_of(small_config("surf", {"feedback.budget=100", "feedback.interval=500", "steps=2000"})),
            (std::vector<int64_t>{1000, 1500}));
  // Budget exactly 2 rounds.
  EXPECT_EQ(steps_of(small_config("surf", {"feedback.budget=20", "feedback.interval=500", "steps=9000"})),
            (std::vector<int64_t>{1000, 1500}));
}

TEST(Experiment, PlainSacUsesTheTrueRewardAndNoFeedback) {
  Experiment experiment(small_config("sac", {"steps=1500"}));
  Recorder r;
  experiment.run(&r);
  EXPECT_TRUE(r.round_steps.empty());
  EXPECT_TRUE(planned_feedback_rounds(experiment.config()).empty());
  EXPECT_EQ(experiment.learner(), nullptr);
  EXPECT_EQ(experiment.agent().updates(), 1500 - 200);  // from the end of the seed steps, as train_SAC.py
  // The buffer holds the task's reward (walker rewards lie in [0, 1]).
  const auto [lo, hi] = reward_range(experiment.replay());
  EXPECT_GE(lo, 0.0f);
  EXPECT_LE(hi, 1.0f);
}

TEST(Experiment, SurfSmokeRunStoresLabelledAndUnlabelledPairs) {
  Experiment experiment(small_config("surf"));
  Recorder r;
  experiment.run(&r);
  ASSERT_NE(experiment.in_process_learner(), nullptr);
  EXPECT_EQ(r.round_steps, (std::vector<int64_t>{1000, 2000}));
  EXPECT_EQ(experiment.in_process_learner()->labelled().size(), 20);
  EXPECT_EQ(experiment.in_process_learner()->labelled().length(), 60);  // segment 50 + 2 * window 5
  for (double m : r.eval_means) EXPECT_TRUE(std::isfinite(m));
  // Each round scores the model before and after its update on fresh pairs of the episode store.
  for (const auto& round : r.rounds) {
    EXPECT_GE(round.model_accuracy_before, 0.0);
    EXPECT_LE(round.model_accuracy_before, 1.0);
    EXPECT_GE(round.model_accuracy_after, 0.0);
    EXPECT_LE(round.model_accuracy_after, 1.0);
    EXPECT_NE(round.model_accuracy_before, round.model_accuracy_after) << "the update changed the model";
  }
  // After the last relabel the buffer's rewards are the ensemble's tanh outputs.
  const auto [lo, hi] = reward_range(experiment.replay());
  EXPECT_GT(lo, -1.0f);
  EXPECT_LT(hi, 1.0f);
}

// The round's query figures (issue 18's "query quality"): the mean reward gap equals the one recomputed from
// the labelled store, the model's accuracy on the queries is a fraction (its value: loop_query_measures_test),
// and the segments' age follows the pool: 0 with a pool of one episode, at most the episodes seen so far
// otherwise.
TEST(Experiment, RoundsMeasureTheirQueries) {
  for (const int pool : {1, 100}) {
    SCOPED_TRACE("pool " + std::to_string(pool));
    Experiment experiment(
        small_config("pebble", {"steps=3500", "feedback.budget=30", "feedback.pool=" + std::to_string(pool)}));
    Recorder r;
    experiment.run(&r);
    const reward::PairStore& labelled = experiment.in_process_learner()->labelled();
    ASSERT_EQ(r.rounds.size(), 3u);
    int64_t first = 0;
    bool older = false;
    for (size_t k = 0; k < r.rounds.size(); ++k) {
      const FeedbackRoundStats& round = r.rounds[k];
      ASSERT_EQ(round.labelled, round.asked) << "the oracle labels every query";
      double gap = 0;
      int distinct = 0;
      for (int64_t i = first; i < first + round.labelled; ++i) {
        const int h = labelled.length();
        const double r0 = Eigen::Map<const Eigen::VectorXf>(labelled.true_rewards(i, 0), h).sum();
        const double r1 = Eigen::Map<const Eigen::VectorXf>(labelled.true_rewards(i, 1), h).sum();
        if (r0 == r1) continue;
        gap += std::abs(r1 - r0) / h;
        ++distinct;
      }
      first += round.labelled;
      ASSERT_GT(distinct, 0);
      // float sums in another order: equal to about 1e-7
      EXPECT_NEAR(round.query_reward_gap, gap / distinct, 1e-6 * gap / distinct);
      EXPECT_GE(round.query_model_accuracy, 0.0);
      EXPECT_LE(round.query_model_accuracy, 1.0);
      // Round k at step 1000 (k + 1) of 1000-step episodes: k + 1 complete episodes, so ages 0..k.
      EXPECT_GE(round.query_episode_age, 0.0);
      EXPECT_LE(round.query_episode_age, pool == 1 ? 0.0 : static_cast<double>(k));
      older = older || round.query_episode_age > 0.0;
      EXPECT_TRUE(std::isfinite(round.label_distance) && round.label_distance > 0.0) << round.label_distance;
    }
    EXPECT_EQ(older, pool > 1) << "a larger pool also queries older episodes";
  }
}

TEST(Experiment, SameSeedSameRunInFp32) {
  auto run = [](uint64_t seed) {
    Experiment e(small_config("pebble", {"steps=2000", "seed=" + std::to_string(seed)}));
    Recorder r;
    e.run(&r);
    return r.eval_means;
  };
  const auto a = run(3), b = run(3), c = run(4);
  ASSERT_EQ(a.size(), 2u);
  EXPECT_EQ(a, b);  // bit-identical evaluation returns
  EXPECT_NE(a, c);
}

// Keeps every transition with the state it was taken in.
struct StateRecorder : ExperimentObserver {
  bool want = true;
  struct Kept {
    SimState state;
    Eigen::VectorXf action, next_obs;
    double reward = 0.0;
    int episode_step = 0;
  };
  std::vector<Kept> kept;
  int without_state = 0;
  std::vector<double> eval_means;
  bool wants_sim_states() const override { return want; }
  void on_evaluation(const EvaluationSummary& e) override { eval_means.push_back(e.mean_return); }
  void on_transition(const TransitionRecord& t) override {
    if (!t.state_before) {
      ++without_state;
      return;
    }
    kept.push_back({*t.state_before, *t.action, *t.next_obs, t.true_reward, t.episode_step});
  }
};

TEST(Experiment, TransitionsCarryTheStateTheActionWasTakenIn) {
  const ExperimentConfig config = small_config("sac", {"steps=1300"});
  Experiment experiment(config);
  StateRecorder r;
  experiment.run(&r);
  ASSERT_EQ(r.without_state, 0);
  ASSERT_EQ(r.kept.size(), 1300u);
  // Restoring the state and applying the action gives the recorded step again, bit for bit: at the first
  // step of both episodes, inside them (seed-step and policy actions) and at the time limit.
  auto task = make_task(config.task);
  int checked = 0;
  for (size_t i = 0; i < r.kept.size(); ++i) {
    const auto& k = r.kept[i];
    if (!(i % 97 == 0 || k.episode_step == 0 || i + 1 == r.kept.size() || (i + 1 < r.kept.size() &&
                                                                            r.kept[i + 1].episode_step == 0)))
      continue;
    task->restore_state(k.state);
    EXPECT_EQ(k.state.episode_step, k.episode_step) << "step " << i;
    const StepResult result = task->step(k.action.cast<double>());
    ASSERT_EQ(result.observation.cast<float>(), k.next_obs) << "step " << i;
    ASSERT_EQ(result.reward, k.reward) << "step " << i;
    ++checked;
  }
  EXPECT_GE(checked, 16);

  // Saving the states does not change the run; an observer that does not ask gets none.
  Experiment plain(config);
  StateRecorder none;
  none.want = false;
  plain.run(&none);
  EXPECT_EQ(none.without_state, 1300);
  EXPECT_TRUE(none.kept.empty());
  ASSERT_FALSE(r.eval_means.empty());
  EXPECT_EQ(none.eval_means, r.eval_means);
}

}  // namespace
}  // namespace surf
