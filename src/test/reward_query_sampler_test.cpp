// A feedback round's query sampling end to end: first round uniform, later rounds scored by the ensemble.
#include "surf/reward/query_sampler.h"

#include <gtest/gtest.h>

#include <algorithm>

namespace surf::reward {
namespace {

EpisodeStore episodes_for_test() {
  EpisodeStore store(3, 1);
  Rng rng(2);
  for (int e = 0; e < 5; ++e)
    for (int t = 0; t < 80; ++t)
      store.add(Eigen::Vector3f(float(rng.normal()), float(rng.normal()), float(e)),
                Eigen::VectorXf::Constant(1, float(rng.uniform(-1, 1))), float(rng.uniform()), t == 79);
  return store;
}

RewardEnsembleConfig config_for_test() {
  RewardEnsembleConfig c;
  c.obs_dim = 3;
  c.action_dim = 1;
  c.hidden = {16, 16};
  c.precision = nn::Precision::kFp32;
  return c;
}

TEST(QuerySampler, FirstRoundIsUniformAndLaterRoundsPickTopDisagreement) {
  const EpisodeStore episodes = episodes_for_test();
  Rng init(1);
  RewardEnsemble ensemble(config_for_test(), init);
  PairStore labelled(20, 4, 100, true);
  QuerySamplingConfig config;
  config.segment_length = 20;
  // First round: exactly the uniform draw (same rng stream as sampling M pairs directly).
  Rng a(5), b(5);
  SegmentPairs first = sample_queries(episodes, ensemble, labelled, config, 6, true, a);
  SegmentPairs direct = episodes.sample_pairs(6, 20, b);
  EXPECT_EQ(first.first, direct.first);
  // Later round: the selected pairs are the top-M by disagreement among the 10 M candidates.
  Rng c(7), d(7);
  SegmentPairs picked = sample_queries(episodes, ensemble, labelled, config, 6, false, c);
  SegmentPairs pool = episodes.sample_pairs(60, 20, d);
  MemberReturns r0, r1;
  ensemble.segment_returns(pool, r0, r1);
  const std::vector<int> top = top_k(disagreement_scores(r0, r1), 6);
  EXPECT_EQ(picked.first, pool.select(top).first);
  EXPECT_EQ(picked.reward_second, pool.select(top).reward_second);
}

TEST(QuerySampler, GapPicksTheLargestPredictedDifferencesWithOneMember) {
  const EpisodeStore episodes = episodes_for_test();
  RewardEnsembleConfig one = config_for_test();
  one.members = 1;  // QPA's E = 1, where disagreement cannot score
  Rng init(1);
  RewardEnsemble ensemble(one, init);
  PairStore labelled(20, 4, 100, true);
  QuerySamplingConfig config;
  config.segment_length = 20;
  config.scheme = QueryScheme::kGap;
  Rng c(7), d(7);
  SegmentPairs picked = sample_queries(episodes, ensemble, labelled, config, 6, false, c);
  SegmentPairs pool = episodes.sample_pairs(60, 20, d);
  MemberReturns r0, r1;
  ensemble.segment_returns(pool, r0, r1);
  ASSERT_EQ(r0.rows(), 1);
  const Eigen::VectorXd gaps = gap_scores(r0, r1);
  const std::vector<int> top = top_k(gaps, 6);
  EXPECT_EQ(picked.first, pool.select(top).first);
  // Every picked pair's predicted gap is at least every unpicked one's.
  double smallest_picked = 1e300, largest_left = -1;
  for (int i = 0; i < 60; ++i) {
    const bool in = std::find(top.begin(), top.end(), i) != top.end();
    if (in) smallest_picked = std::min(smallest_picked, gaps(i));
    else largest_left = std::max(largest_left, gaps(i));
  }
  EXPECT_GE(smallest_picked, largest_left);
  EXPECT_GT(gaps.maxCoeff(), 0.0);
}

TEST(QuerySampler, KCenterUsesLabelledPairs) {
  const EpisodeStore episodes = episodes_for_test();
  Rng init(1);
  RewardEnsemble ensemble(config_for_test(), init);
  PairStore labelled(20, 4, 100, true);
  Rng r(3);
  SegmentPairs seed_pairs = episodes.sample_pairs(4, 20, r);
  labelled.add(seed_pairs, {0, 1, 0, 1});
  QuerySamplingConfig config;
  config.segment_length = 20;
  for (auto scheme : {QueryScheme::kKCenter, QueryScheme::kKCenterDisagreement, QueryScheme::kKCenterEntropy,
                      QueryScheme::kEntropy}) {
    config.scheme = scheme;
    SegmentPairs q = sample_queries(episodes, ensemble, labelled, config, 5, false, r);
    EXPECT_EQ(q.size(), 5) << to_string(scheme);
    q.validate();
  }
  config.segment_length = 30;  // labelled pairs have 20 steps
  config.scheme = QueryScheme::kKCenter;
  EXPECT_THROW(sample_queries(episodes, ensemble, labelled, config, 5, false, r), std::invalid_argument);
}

}  // namespace
}  // namespace surf::reward
