// A feedback round's measure of its own queries (issue 18's "query quality"): query_model_accuracy is the
// reward model's accuracy on the round's queries BEFORE it learns from them. Recomputed here step by step
// through PreferenceLearner::predict (one row at a time, not the batched scoring the learner uses) with the
// model as it stands when the round opens, and compared with the same model after the round's update.
#include <gtest/gtest.h>

#include <vector>

#include "surf/common/rng.h"
#include "surf/loop/preference_learner.h"

namespace surf {
namespace {

constexpr int kObs = 6, kAct = 2, kEpisode = 200;

// The fraction of queries with distinct true returns over the judged window whose order the model's summed
// per-step predictions get right, and how many such queries there are.
double accuracy_by_steps(PreferenceLearner& learner, const reward::SegmentPairs& q, int* distinct) {
  const int w0 = learner.segment().label_start(), h = learner.segment().label_steps;
  int correct = 0, n = 0;
  for (int i = 0; i < q.size(); ++i) {
    const double t0 = q.reward_first.row(i).segment(w0, h).sum(), t1 = q.reward_second.row(i).segment(w0, h).sum();
    if (t0 == t1) continue;
    double p0 = 0, p1 = 0;
    for (int t = w0; t < w0 + h; ++t) {
      const Eigen::VectorXf f0 = q.first.row(int64_t(i) * q.length + t).transpose();
      const Eigen::VectorXf f1 = q.second.row(int64_t(i) * q.length + t).transpose();
      p0 += learner.predict(f0.head(kObs), f0.tail(kAct));
      p1 += learner.predict(f1.head(kObs), f1.tail(kAct));
    }
    correct += (p1 > p0) == (t1 > t0) ? 1 : 0;
    ++n;
  }
  *distinct = n;
  return n > 0 ? double(correct) / n : -1.0;
}

TEST(QueryMeasures, ModelAccuracyIsTheModelsBeforeTheRoundsUpdate) {
  for (const char* method : {"pebble", "surf"}) {
    SCOPED_TRACE(method);
    const auto config = load_experiment_config(SURF_CONFIG_DEFAULT, "smoke", {std::string("method=") + method,
                                                                              "precision=fp32"});
    PreferenceLearner learner(config, kObs, kAct, kEpisode, 7);
    Rng rng(11);
    std::vector<double> before, after, reported;
    for (int round = 0; round < 2; ++round) {
      for (int t = 0; t < 2 * kEpisode; ++t) {  // two more episodes, reward informative in obs[0]
        Eigen::VectorXf o(kObs), a(kAct);
        for (int k = 0; k < kObs; ++k) o(k) = float(rng.normal());
        for (int k = 0; k < kAct; ++k) a(k) = float(rng.uniform(-1, 1));
        learner.add_step(o, a, 0.5f + 0.5f * std::tanh(o(0)), (t + 1) % kEpisode == 0);
      }
      const reward::SegmentPairs& q = learner.begin_round(20);
      ASSERT_GT(q.size(), 0);
      int n = 0;
      before.push_back(accuracy_by_steps(learner, q, &n));
      ASSERT_GT(n, 0);
      std::vector<teacher::Preference> answers;  // the oracle over the judged window
      const int w0 = learner.segment().label_start(), h = learner.segment().label_steps;
      for (int i = 0; i < q.size(); ++i)
        answers.push_back(q.reward_first.row(i).segment(w0, h).sum() >= q.reward_second.row(i).segment(w0, h).sum()
                              ? teacher::Preference::kFirst
                              : teacher::Preference::kSecond);
      const reward::SegmentPairs asked = q;  // complete_round may reuse the open round's storage
      const FeedbackRoundStats stats = learner.complete_round(answers);
      reported.push_back(stats.query_model_accuracy);
      after.push_back(accuracy_by_steps(learner, asked, &n));
      // Per-step float sums in another order than the batched scoring: a near-tie could flip one pair, 1/n.
      EXPECT_NEAR(stats.query_model_accuracy, before.back(), 1.0 / n + 1e-12) << "round " << round;
    }
    // The same model after learning those very labels orders them better: so "before" is not "after".
    for (size_t r = 0; r < before.size(); ++r) {
      EXPECT_GT(after[r], before[r] + 0.1) << "round " << r << ": before " << before[r] << ", after " << after[r];
      EXPECT_LT(reported[r], after[r]) << "round " << r;
    }
  }
}

}  // namespace
}  // namespace surf
