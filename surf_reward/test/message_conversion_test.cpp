// surf_core <-> surf_msgs conversions of the reward learner: queries, choices, transitions, model snapshots, PPE's
// coverage model.
#include <gtest/gtest.h>

#include <cmath>

#include "surf/loop/experiment_config.h"
#include "surf/loop/preference_learner.h"
#include "surf/reward/episode_store.h"
#include "surf_reward/coverage_model_conversion.h"
#include "surf_reward/message_conversion.h"

namespace surf_reward {
namespace {

surf::reward::SegmentPairs some_pairs(int n) {
  surf::reward::EpisodeStore store(3, 2);
  surf::Rng rng(1);
  for (int e = 0; e < 3; ++e)
    for (int t = 0; t < 30; ++t)
      store.add(Eigen::Vector3f(e, t, float(rng.normal())), Eigen::Vector2f(-t, 0.5f), 10.0f * e + t, t == 29);
  return store.sample_pairs(n, 8, rng);
}

TEST(MessageConversion, QueriesRoundTripWithOrigins) {
  const auto pairs = some_pairs(4);
  std::vector<surf_msgs::SegmentPairQuery> queries;
  for (int i = 0; i < pairs.size(); ++i) {
    queries.push_back(to_query_msg(pairs, i, 3, true));
    queries.back().query_id = 100 + i;
  }
  EXPECT_EQ(queries[1].first.steps, 8u);
  EXPECT_EQ(queries[1].first.obs.size(), 24u);
  EXPECT_EQ(queries[1].first.action.size(), 16u);
  EXPECT_EQ(queries[1].first.episode, uint32_t(pairs.origins[1].episode_first));
  EXPECT_EQ(queries[1].second.start_step, uint32_t(pairs.origins[1].start_second));
  const auto back = from_query_msgs(queries);
  EXPECT_EQ(back.first, pairs.first);
  EXPECT_EQ(back.second, pairs.second);
  EXPECT_EQ(back.reward_first, pairs.reward_first);
  EXPECT_EQ(back.reward_second, pairs.reward_second);
  EXPECT_EQ(back.origins, pairs.origins);

  // Malformed: a short array, NaN, a human query without rewards.
  auto bad = queries;
  bad[2].second.obs.pop_back();
  EXPECT_THROW(from_query_msgs(bad), std::invalid_argument);
  bad = queries;
  bad[0].first.action[3] = NAN;
  EXPECT_THROW(from_query_msgs(bad), std::invalid_argument);
  bad = {to_query_msg(pairs, 0, 3, false)};
  EXPECT_TRUE(bad[0].first.true_reward.empty());
  EXPECT_THROW(from_query_msgs(bad), std::invalid_argument);
  EXPECT_THROW(to_query_msg(pairs, 4, 3, true), std::invalid_argument);
}

TEST(MessageConversion, ChoicesFollowTheDocumentedOrientation) {
  using surf::teacher::Preference;
  EXPECT_EQ(from_choice(surf_msgs::PreferenceLabel::FIRST), Preference::kFirst);
  EXPECT_EQ(from_choice(surf_msgs::PreferenceLabel::SECOND), Preference::kSecond);
  EXPECT_EQ(from_choice(surf_msgs::PreferenceLabel::EQUAL), Preference::kEqual);
  EXPECT_EQ(from_choice(surf_msgs::PreferenceLabel::SKIP), Preference::kSkip);
  for (auto p : {Preference::kFirst, Preference::kSecond, Preference::kEqual, Preference::kSkip})
    EXPECT_EQ(from_choice(to_choice(p)), p);
  EXPECT_THROW(from_choice(7), std::invalid_argument);
}

TEST(MessageConversion, TransitionsAreValidated) {
  surf_msgs::Transition t;
  t.obs = {1, 2, 3};
  t.next_obs = {1, 2, 3};
  t.action = {0.5f, -1.0f};
  EXPECT_NO_THROW(validate_transition(t, 3, 2));
  EXPECT_THROW(validate_transition(t, 4, 2), std::invalid_argument);
  auto bad = t;
  bad.next_obs[1] = INFINITY;
  EXPECT_THROW(validate_transition(bad, 3, 2), std::invalid_argument);
  bad = t;
  bad.action[0] = 1.5f;
  EXPECT_THROW(validate_transition(bad, 3, 2), std::invalid_argument);
  bad = t;
  bad.time_limit = true;
  EXPECT_THROW(validate_transition(bad, 3, 2), std::invalid_argument);
}

TEST(MessageConversion, ModelSnapshotsReproduceTheEnsemble) {
  const surf::ExperimentConfig config =
      surf::load_experiment_config(SURF_CONFIG_DEFAULT, "smoke", {"precision=fp32"});
  const auto ensemble_config = surf::reward_ensemble_config(config, 3, 2);
  surf::Rng a_rng(1), b_rng(2);
  surf::reward::RewardEnsemble a(ensemble_config, a_rng), b(ensemble_config, b_rng);
  const auto msg = to_model_msg(a, 3, 2, 5000, "walker-walk");
  EXPECT_EQ(msg.version, 3u);
  EXPECT_EQ(msg.format, kRewardModelFormat);
  load_model_msg(msg, "walker-walk", b);
  const auto pairs = some_pairs(2);
  EXPECT_EQ(a.predict(pairs.first), b.predict(pairs.first));

  EXPECT_THROW(load_model_msg(msg, "cheetah-run", b), std::invalid_argument);
  auto corrupt = msg;
  corrupt.data[corrupt.data.size() / 2] ^= 0x55;
  EXPECT_THROW(load_model_msg(corrupt, "walker-walk", b), std::runtime_error);
  auto wrong_dims = msg;
  wrong_dims.obs_dim = 4;
  EXPECT_THROW(load_model_msg(wrong_dims, "walker-walk", b), std::invalid_argument);
}

TEST(MessageConversion, CoverageModelsCarryTheNetworkAndItsChecks) {
  surf::reward::MorseConfig config;
  config.obs_dim = 3;
  config.action_dim = 2;
  config.hidden = {8};
  config.batch_size = 4;
  surf::Rng rng(4);
  surf::reward::MorseNetwork net(config, rng);
  surf::nn::Matrix features = surf::nn::Matrix::Constant(6, 5, 0.3f);
  net.train(features, 2, rng);
  const surf::CoverageSnapshot s = surf::make_coverage_snapshot(net, 1, 1000, "walker-walk", "reward bytes");
  const surf_msgs::CoverageModel m = to_coverage_msg(s);
  EXPECT_EQ(m.model_version, 1u);
  EXPECT_EQ(m.iterations, 2);
  EXPECT_EQ(m.data.size(), s.payload.size());
  const surf::CoverageSnapshot back = from_coverage_msg(m);
  EXPECT_EQ(back.payload, s.payload);
  EXPECT_EQ(back.checksum, s.checksum);
  EXPECT_EQ(back.reward_model_checksum, s.reward_model_checksum);
  EXPECT_EQ(back.format, s.format);
  EXPECT_EQ(back.task, s.task);
  EXPECT_EQ(back.feedback_round, 0u);
  EXPECT_EQ(back.step, 1000u);
  EXPECT_EQ(back.obs_dim, 3u);
  EXPECT_EQ(back.action_dim, 2u);
  EXPECT_NO_THROW(surf::read_coverage_snapshot(back, net, "walker-walk", 2));
  surf_msgs::CoverageModel cut = m;
  cut.data.pop_back();
  EXPECT_THROW(surf::read_coverage_snapshot(from_coverage_msg(cut), net, "walker-walk", 2), std::invalid_argument);
}

TEST(MessageConversion, FeedbackRoundFiguresRoundTrip) {
  surf::FeedbackRoundStats s;
  s.round = 3;
  s.asked = 10;
  s.labelled = 9;
  s.total_feedback = 40;
  s.labelled_feedback = 37;
  s.unlabelled_pairs = 400;
  s.teacher_agreement = 0.875;
  s.update.steps = 123;
  s.update.epochs = 7;
  s.update.accuracy = 0.5;
  s.update.labelled_loss = 0.25;
  s.update.unlabelled_loss = 0.125;
  s.update.confident_fraction = 0.0625;
  s.seconds = 1.5;
  s.model_accuracy_before = 0.75;
  s.query_model_accuracy = 0.4;
  s.query_reward_gap = 0.125;
  s.query_episode_age = 3.5;
  s.label_distance = 0.625;
  s.model_accuracy_after = 0.8125;
  const surf_msgs::FeedbackRoundResult m = to_result_msg(s, 20000);
  EXPECT_EQ(m.step, 20000u);
  const surf::FeedbackRoundStats back = from_result_msg(m);
  EXPECT_EQ(back.round, 3);
  EXPECT_EQ(back.asked, 10);
  EXPECT_EQ(back.labelled, 9);
  EXPECT_EQ(back.total_feedback, 40);
  EXPECT_EQ(back.labelled_feedback, 37);
  EXPECT_EQ(back.unlabelled_pairs, 400);
  EXPECT_EQ(back.teacher_agreement, 0.875);
  EXPECT_EQ(back.update.steps, 123);
  EXPECT_EQ(back.update.epochs, 7);
  EXPECT_EQ(back.update.accuracy, 0.5);
  EXPECT_EQ(back.update.labelled_loss, 0.25);
  EXPECT_EQ(back.update.unlabelled_loss, 0.125);
  EXPECT_EQ(back.update.confident_fraction, 0.0625);
  EXPECT_EQ(back.seconds, 1.5);
  EXPECT_EQ(back.model_accuracy_before, 0.75);
  EXPECT_EQ(back.query_model_accuracy, 0.4);
  EXPECT_EQ(back.query_reward_gap, 0.125);
  EXPECT_EQ(back.query_episode_age, 3.5);
  EXPECT_EQ(back.label_distance, 0.625);
  EXPECT_EQ(back.model_accuracy_after, 0.8125);
}

}  // namespace
}  // namespace surf_reward
