// MDQ (docs/ppe.md §4): the kappa split, the sampling probabilities of P_out / P_in, replacement, determinism,
// the D_m cache and the post-filter on SegmentPairs candidates.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "surf/reward/mixture_query.h"

namespace surf::reward {
namespace {

// Two groups of candidates: `ood` of score s_ood first, then `covered` of score s_cov.
struct Groups {
  std::vector<SegmentRef> candidates;
  std::vector<double> scores;
  int ood = 0;
  bool is_ood(int64_t episode) const { return episode < ood; }
};

Groups two_groups(int ood, double s_ood, int covered, double s_cov) {
  Groups g;
  g.ood = ood;
  for (int i = 0; i < ood + covered; ++i) {
    g.candidates.push_back({i, 3 * i});  // episode number = candidate index, so the group is readable
    g.scores.push_back(i < ood ? s_ood : s_cov);
  }
  return g;
}

TEST(MixtureQueryTest, KappaSplitIsExact) {
  const Groups g = two_groups(150, 0.2, 150, 0.9);
  for (int tenths : {0, 3, 5, 10}) {
    for (int b : {0, 1, 5, 10, 25, 100}) {
      MixtureQueryConfig config;
      config.kappa = tenths / 10.0;
      Rng rng(1);
      const MixtureQueries q = mixture_queries(g.candidates, g.scores, b, config, rng);
      EXPECT_EQ(static_cast<int>(q.pairs.size()), b);
      EXPECT_EQ(q.out_of_distribution, tenths * b / 10) << "kappa " << config.kappa << " b " << b;
    }
  }
  EXPECT_EQ(out_of_distribution_pairs(0.29, 100), 29);  // 0.29 * 100 < 29 in double
  EXPECT_EQ(out_of_distribution_pairs(0.5, 25), 12);
}

// Frequency of the OOD group among the FIRST segments of P_out and P_in pairs over many rounds. The first draw
// of every pair is exactly a draw from P (with replacement), so its probability is the stated one.
struct Frequencies {
  double out_first_ood = 0, in_first_ood = 0, out_all_ood = 0;
  int out_draws = 0, in_draws = 0;
};

Frequencies measure(const Groups& g, const MixtureQueryConfig& config, int rounds, int b) {
  Frequencies f;
  int out_first = 0, in_first = 0, out_all = 0;
  for (int r = 0; r < rounds; ++r) {
    Rng rng(1000 + r);
    const MixtureQueries q = mixture_queries(g.candidates, g.scores, b, config, rng);
    for (int i = 0; i < b; ++i) {
      const PairOrigin& p = q.pairs[i];
      if (i < q.out_of_distribution) {
        out_first += g.is_ood(p.episode_first);
        out_all += g.is_ood(p.episode_first) + g.is_ood(p.episode_second);
        ++f.out_draws;
      } else {
        in_first += g.is_ood(p.episode_first);
        ++f.in_draws;
      }
    }
  }
  f.out_first_ood = static_cast<double>(out_first) / f.out_draws;
  f.in_first_ood = static_cast<double>(in_first) / f.in_draws;
  f.out_all_ood = static_cast<double>(out_all) / (2.0 * f.out_draws);
  return f;
}

// 5 binomial standard deviations: a correct sampler fails this about once in 3 million runs.
double bound(double p, int n) { return 5.0 * std::sqrt(p * (1 - p) / n); }

TEST(MixtureQueryTest, OutPairsComeFromTheUncoveredGroupWithTheStatedProbability) {
  // 20 uncovered segments (score 0.2, P_out weight 0.8 each) against 180 covered ones (0.95, weight 0.05):
  // P_out(uncovered) = 16 / (16 + 9) = 0.64, P_in(uncovered) = 4 / (4 + 171) = 0.0229.
  const Groups g = two_groups(20, 0.2, 180, 0.95);
  const double p_out = 16.0 / 25.0, p_in = 4.0 / 175.0;
  for (bool replacement : {true, false}) {
    SCOPED_TRACE(replacement ? "with replacement" : "without replacement");
    MixtureQueryConfig config;
    config.with_replacement = replacement;
    const Frequencies f = measure(g, config, 800, 10);
    ASSERT_EQ(f.out_draws, 4000);
    if (replacement) {
      EXPECT_NEAR(f.out_first_ood, p_out, bound(p_out, f.out_draws));
      EXPECT_NEAR(f.in_first_ood, p_in, bound(p_in, f.in_draws));
      // The second segment excludes only the first: still close to P_out (19 vs 20 candidates at most).
      EXPECT_NEAR(f.out_all_ood, p_out, 0.02 + bound(p_out, 2 * f.out_draws));
    } else {
      // Depletion within a round (10 segments of 200) shifts later draws towards the covered group, but the
      // share stays far above uniform (0.1) and the first pair's first draw is exact.
      EXPECT_GT(f.out_all_ood, 0.5);
      EXPECT_LT(f.in_first_ood, 0.05);
      int first_ood = 0;
      const int rounds = 2000;
      for (int r = 0; r < rounds; ++r) {
        Rng rng(5000 + r);
        first_ood += g.is_ood(mixture_queries(g.candidates, g.scores, 10, config, rng).pairs[0].episode_first);
      }
      EXPECT_NEAR(static_cast<double>(first_ood) / rounds, p_out, bound(p_out, rounds));
    }
  }
}

TEST(MixtureQueryTest, WithoutReplacementUsesEachSegmentOnce) {
  const Groups g = two_groups(15, 0.0, 15, 1.0);
  MixtureQueryConfig config;
  for (int seed = 0; seed < 50; ++seed) {
    Rng rng(seed);
    const MixtureQueries q = mixture_queries(g.candidates, g.scores, 10, config, rng);
    std::set<int64_t> seen;
    for (int i = 0; i < 10; ++i) {
      const PairOrigin& p = q.pairs[i];
      EXPECT_TRUE(seen.insert(p.episode_first).second);
      EXPECT_TRUE(seen.insert(p.episode_second).second);
      // Scores 0 and 1 separate the groups completely: P_out never picks a covered segment, P_in never an
      // uncovered one.
      const bool out = i < q.out_of_distribution;
      EXPECT_EQ(g.is_ood(p.episode_first), out);
      EXPECT_EQ(g.is_ood(p.episode_second), out);
      EXPECT_EQ(p.start_first, 3 * p.episode_first);  // the descriptor is carried through unchanged
    }
  }
  // 30 candidates hold 15 pairs without replacement, not 16.
  Rng rng(1);
  EXPECT_THROW(mixture_queries(g.candidates, g.scores, 16, config, rng), std::invalid_argument);
  config.with_replacement = true;
  const MixtureQueries q = mixture_queries(g.candidates, g.scores, 40, config, rng);
  for (const PairOrigin& p : q.pairs) EXPECT_NE(p.episode_first, p.episode_second);
}

TEST(MixtureQueryTest, DeterministicForASeed) {
  const Groups g = two_groups(40, 0.3, 60, 0.8);
  MixtureQueryConfig config;
  Rng a(9), b(9), c(10);
  const auto qa = mixture_queries(g.candidates, g.scores, 10, config, a);
  const auto qb = mixture_queries(g.candidates, g.scores, 10, config, b);
  const auto qc = mixture_queries(g.candidates, g.scores, 10, config, c);
  EXPECT_EQ(qa.pairs, qb.pairs);
  EXPECT_NE(qa.pairs, qc.pairs);
}

TEST(MixtureQueryTest, DegenerateWeightsFallBackToUniformAndBadInputThrows) {
  MixtureQueryConfig config;
  const Groups all_covered = two_groups(0, 0.0, 20, 1.0);  // P_out has no mass: uniform
  Rng rng(2);
  const MixtureQueries q = mixture_queries(all_covered.candidates, all_covered.scores, 4, config, rng);
  EXPECT_EQ(q.out_of_distribution, 2);
  EXPECT_EQ(q.pairs.size(), 4u);
  Groups bad = two_groups(5, 0.2, 5, 0.9);
  bad.scores[3] = 1.5;
  EXPECT_THROW(mixture_queries(bad.candidates, bad.scores, 2, config, rng), std::invalid_argument);
  bad.scores.pop_back();
  EXPECT_THROW(mixture_queries(bad.candidates, bad.scores, 2, config, rng), std::invalid_argument);
  config.kappa = 1.5;
  const Groups ok = two_groups(5, 0.2, 5, 0.9);
  EXPECT_THROW(mixture_queries(ok.candidates, ok.scores, 2, config, rng), std::invalid_argument);
}

TEST(MixtureQueryTest, StepCacheScoresSegmentsAndEvicts) {
  StepUncertaintyCache cache;
  cache.set_episode(7, {0.0f, 0.2f, 0.4f, 0.6f, 0.8f, 1.0f});
  cache.set_episode(8, std::vector<float>(10, 0.5f));
  EXPECT_NEAR(cache.segment_score({7, 1}, 3), 1.0 - 0.4, 1e-7);
  EXPECT_NEAR(cache.segment_score({8, 6}, 4), 0.5, 1e-7);
  EXPECT_THROW(cache.segment_score({7, 4}, 3), std::invalid_argument);  // past the episode's end
  EXPECT_THROW(cache.segment_score({9, 0}, 3), std::invalid_argument);  // not cached
  EXPECT_THROW(cache.set_episode(9, {0.5f, 1.2f}), std::invalid_argument);
  // Starts 0 .. T - L - 1, as the episode store's sampler: (6 - 3) + (10 - 3) segments of length 3.
  const std::vector<SegmentRef> all = cache.all_segments(3);
  ASSERT_EQ(all.size(), 10u);
  EXPECT_EQ(all.front(), (SegmentRef{7, 0}));
  EXPECT_EQ(all[2], (SegmentRef{7, 2}));
  EXPECT_EQ(all.back(), (SegmentRef{8, 6}));
  const std::vector<double> scores = cache.segment_scores(all, 3);
  EXPECT_NEAR(scores[0], 1.0 - 0.2, 1e-7);
  cache.drop_before(8);
  EXPECT_FALSE(cache.contains(7));
  EXPECT_TRUE(cache.contains(8));
  EXPECT_EQ(cache.num_episodes(), 1);
}

TEST(MixtureQueryTest, PostFilterOnSegmentPairsCopiesTheChosenSegments) {
  const int n = 20, length = 4, dim = 3;
  SegmentPairs candidates(n, length, dim);
  Eigen::VectorXf m_first(n * length), m_second(n * length);
  for (int p = 0; p < n; ++p) {
    // Feature value identifies the segment: 100 p + side; first segments uncovered (M 0.9), second covered.
    candidates.first.middleRows(p * length, length).setConstant(100.0f * p);
    candidates.second.middleRows(p * length, length).setConstant(100.0f * p + 1);
    candidates.reward_first.row(p).setConstant(static_cast<float>(p));
    candidates.reward_second.row(p).setConstant(-static_cast<float>(p));
    candidates.origins.push_back(PairOrigin{p, p + 1, 1000 + p, p + 2});
    m_first.segment(p * length, length).setConstant(1.0f);
    m_second.segment(p * length, length).setConstant(0.0f);
  }
  MixtureQueryConfig config;
  Rng rng(3);
  int ood = -1;
  const SegmentPairs q = mixture_queries_from_pairs(candidates, m_first, m_second, 6, config, rng, &ood);
  ASSERT_EQ(ood, 3);
  ASSERT_EQ(q.size(), 6);
  ASSERT_EQ(q.origins.size(), 6u);
  q.validate();
  for (int i = 0; i < 6; ++i) {
    const PairOrigin& o = q.origins[i];
    const bool out = i < ood;
    for (int side = 0; side < 2; ++side) {
      const int64_t episode = side == 0 ? o.episode_first : o.episode_second;
      const int64_t start = side == 0 ? o.start_first : o.start_second;
      const float feature = (side == 0 ? q.first : q.second)(int64_t(i) * length, 0);
      const float reward = (side == 0 ? q.reward_first : q.reward_second)(i, 0);
      // Uncovered = the candidates' first segments (episodes 0..19); covered = their second (1000..1019).
      EXPECT_EQ(episode < 1000, out) << "pair " << i << " side " << side;
      const int p = static_cast<int>(episode < 1000 ? episode : episode - 1000);
      EXPECT_EQ(start, episode < 1000 ? p + 1 : p + 2);
      EXPECT_EQ(feature, episode < 1000 ? 100.0f * p : 100.0f * p + 1);
      EXPECT_EQ(reward, episode < 1000 ? p : -p);
    }
  }
  Eigen::VectorXf short_m = m_first.head(5);
  EXPECT_THROW(mixture_queries_from_pairs(candidates, short_m, m_second, 2, config, rng), std::invalid_argument);
}

}  // namespace
}  // namespace surf::reward
