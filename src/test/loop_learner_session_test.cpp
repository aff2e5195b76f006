// LearnerSession: the reward learner's protocol rules without ROS (the rules reward_node's services follow):
// transitions in order with resends skipped, round requests decided by the RunFeedbackRound rules, query ids,
// labels checked against their round and stored answer, completion, asynchronous queueing, and a replay of the
// same calls reaching the same model.
#include <gtest/gtest.h>

#include <vector>

#include "surf/common/rng.h"
#include "surf/loop/learner_session.h"

namespace surf {
namespace {

constexpr int kObs = 6, kAct = 2, kEpisode = 200;

ExperimentConfig smoke() {
  return load_experiment_config(SURF_CONFIG_DEFAULT, "smoke", {"method=pebble", "precision=fp32"});
}

struct Stream {  // a seeded stream of steps with an informative reward
  std::vector<std::vector<float>> obs, act;
  std::vector<float> reward;
  explicit Stream(int steps) {
    Rng rng(3);
    for (int t = 0; t < steps; ++t) {
      std::vector<float> o(kObs), a(kAct);
      for (auto& v : o) v = float(rng.normal());
      for (auto& v : a) v = float(rng.uniform(-1, 1));
      reward.push_back(0.5f + 0.5f * std::tanh(o[0]));
      obs.push_back(o);
      act.push_back(a);
    }
  }
};

void store(LearnerSession& s, const Stream& data, uint64_t from, uint64_t to) {
  std::vector<uint64_t> steps;
  for (uint64_t t = from; t < to; ++t) steps.push_back(t);
  size_t held = 0;
  ASSERT_EQ(s.check_steps(steps, &held), "");
  for (size_t i = held; i < steps.size(); ++i) {
    const uint64_t t = steps[i];
    s.store_step(data.obs[t].data(), data.act[t].data(), data.reward[t], (t + 1) % kEpisode == 0);
  }
}

RoundRequest request(uint64_t step, int queries, bool wait = true) {
  RoundRequest r;
  r.step = step;
  r.max_queries = queries;
  r.recent_true_returns = {10.0, 20.0};
  r.wait = wait;
  return r;
}

// Answers the open round by the true reward sums (first better when its sum is larger).
void answer_all(LearnerSession& s) {
  const auto& pairs = s.learner().open_queries();
  for (size_t i = 0; i < s.open_ids().size(); ++i) {
    const uint64_t id = s.open_ids()[i];
    const auto pref = pairs.reward_first.row(Eigen::Index(i)).sum() >= pairs.reward_second.row(Eigen::Index(i)).sum()
                          ? teacher::Preference::kFirst
                          : teacher::Preference::kSecond;
    ASSERT_EQ(s.check_label(id, s.issued(id)->round, pref), "");
    EXPECT_TRUE(s.accept_label(id, pref));
  }
}

TEST(LearnerSession, TransitionsFollowOnAndResendsAreSkipped) {
  const auto config = smoke();
  PreferenceLearner learner(config, kObs, kAct, kEpisode, 5);
  LearnerSession s(learner, config.feedback.budget);
  const Stream data(400);
  store(s, data, 0, 150);
  EXPECT_EQ(s.next_step(), 150u);
  size_t held = 99;
  EXPECT_EQ(s.check_steps({140, 141, 150, 151}, &held), "");  // a resend overlapping the new steps
  EXPECT_EQ(held, 2u);
  EXPECT_NE(s.check_steps({150, 152}, &held).find("a gap"), std::string::npos);
  EXPECT_NE(s.check_steps({151}, &held).find("step 150 was expected"), std::string::npos);
  EXPECT_EQ(s.check_steps({10, 11}, &held), "");  // wholly held: nothing to store
  EXPECT_EQ(held, 2u);
}

TEST(LearnerSession, RoundRequestsFollowTheRunFeedbackRoundRules) {
  const auto config = smoke();
  PreferenceLearner learner(config, kObs, kAct, kEpisode, 5);
  LearnerSession s(learner, config.feedback.budget);
  const Stream data(600);
  std::string why;
  store(s, data, 0, 100);
  EXPECT_EQ(s.decide(request(100, 10), &why), RoundDecision::kRefuse);  // no complete episode yet
  EXPECT_FALSE(why.empty());
  store(s, data, 100, 400);
  EXPECT_EQ(s.decide(request(300, 10), &why), RoundDecision::kRefuse);
  EXPECT_NE(why.find("send them first"), std::string::npos);
  EXPECT_EQ(s.decide(request(400, config.feedback.budget + 1), &why), RoundDecision::kRefuse);
  EXPECT_NE(why.find("left in the budget"), std::string::npos);
  EXPECT_EQ(s.decide(request(400, 0), &why), RoundDecision::kRefuse);
  ASSERT_EQ(s.decide(request(400, 10), &why), RoundDecision::kOpen);
  bool opened = false;
  ASSERT_EQ(s.request_round(request(400, 10), &opened), "");
  EXPECT_TRUE(opened);
  EXPECT_EQ(s.open_ids().size(), 10u);
  EXPECT_EQ(s.budget_left(), config.feedback.budget - 10);
  EXPECT_EQ(s.decide(request(400, 10), &why), RoundDecision::kWait);  // the agent asking again
  store(s, data, 400, 450);
  EXPECT_EQ(s.decide(request(450, 10), &why), RoundDecision::kRefuse);  // a second synchronous round overtaking
  EXPECT_NE(why.find("still open"), std::string::npos);

  // Labels: unknown ids, wrong rounds, closed rounds, different answers to stored ones.
  const uint64_t id = s.open_ids()[0];
  EXPECT_NE(s.check_label(999, 0, teacher::Preference::kFirst).find("unknown query id"), std::string::npos);
  EXPECT_NE(s.check_label(id, 3, teacher::Preference::kFirst).find("belongs to round 0"), std::string::npos);
  EXPECT_TRUE(s.accept_label(id, teacher::Preference::kSecond));
  EXPECT_EQ(s.check_label(id, 0, teacher::Preference::kSecond), "");  // a resend
  EXPECT_FALSE(s.accept_label(id, teacher::Preference::kSecond));
  EXPECT_NE(s.check_label(id, 0, teacher::Preference::kFirst).find("different stored answer"), std::string::npos);
  EXPECT_EQ(s.answered(), 1);
  EXPECT_FALSE(s.all_answered());
  for (size_t i = 1; i < s.open_ids().size(); ++i) s.accept_label(s.open_ids()[i], teacher::Preference::kFirst);
  ASSERT_TRUE(s.all_answered());
  const FeedbackRoundStats stats = s.complete_round();
  EXPECT_EQ(stats.asked, 10);
  EXPECT_EQ(s.model_version(), 1u);
  EXPECT_EQ(s.model_step(), 400u);
  EXPECT_FALSE(s.round_open());
  EXPECT_NE(s.check_label(id, 0, teacher::Preference::kFirst).find("different stored answer"), std::string::npos);
  EXPECT_EQ(s.decide(request(400, 10), &why), RoundDecision::kAnswerLast);  // the agent's resend after a lost answer
  EXPECT_EQ(s.labels_accepted(), 11u);
}

TEST(LearnerSession, AsynchronousRequestsQueueBehindTheOpenRound) {
  const auto config = smoke();
  PreferenceLearner learner(config, kObs, kAct, kEpisode, 5);
  LearnerSession s(learner, config.feedback.budget);
  const Stream data(800);
  store(s, data, 0, 400);
  std::string why;
  bool opened = false;
  ASSERT_EQ(s.decide(request(400, 10, false), &why), RoundDecision::kOpen);
  ASSERT_EQ(s.request_round(request(400, 10, false), &opened), "");
  EXPECT_TRUE(opened);
  store(s, data, 400, 600);
  ASSERT_EQ(s.decide(request(600, 10, false), &why), RoundDecision::kOpen);
  ASSERT_EQ(s.request_round(request(600, 10, false), &opened), "");
  EXPECT_FALSE(opened);  // queued
  EXPECT_EQ(s.budget_left(), 0);
  EXPECT_EQ(s.decide(request(600, 10, false), &why), RoundDecision::kAcknowledge);  // a resend
  EXPECT_EQ(s.decide(request(600, 10, true), &why), RoundDecision::kRefuse);        // sync cannot overtake
  answer_all(s);
  s.complete_round();
  EXPECT_EQ(s.open_queued(), "");
  EXPECT_TRUE(s.round_open());
  EXPECT_EQ(s.open_step(), 600u);
  EXPECT_EQ(s.open_ids().front(), 11u);  // ids continue over the run
}

TEST(LearnerSession, TheSameCallsGiveTheSameModel) {
  const auto config = smoke();
  std::vector<std::vector<float>> predictions;
  for (int run = 0; run < 2; ++run) {
    PreferenceLearner learner(config, kObs, kAct, kEpisode, 5);
    LearnerSession s(learner, config.feedback.budget);
    const Stream data(800);
    for (uint64_t round_step : {400u, 800u}) {
      store(s, data, s.next_step(), round_step);
      bool opened = false;
      ASSERT_EQ(s.request_round(request(round_step, 10), &opened), "");
      answer_all(s);
      s.complete_round();
    }
    std::vector<float> p;
    for (int t = 0; t < 20; ++t) {
      const Eigen::Map<const Eigen::VectorXf> o(data.obs[t].data(), kObs), a(data.act[t].data(), kAct);
      p.push_back(learner.predict(o, a));
    }
    predictions.push_back(p);
  }
  EXPECT_EQ(predictions[0], predictions[1]);
}

}  // namespace
}  // namespace surf
