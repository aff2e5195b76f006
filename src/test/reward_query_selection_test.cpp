// Query-selection scores and schemes on hand-made ensembles (no network involved).
#include "surf/reward/query_selection.h"

#include <cmath>

#include <gtest/gtest.h>

namespace surf::reward {
namespace {

TEST(QueryScores, DisagreementIsPopulationStdOfFirstPreferredProbability) {
  // 3 members x 2 pairs. Pair 0: members agree (same returns); pair 1: they disagree.
  MemberReturns r0(3, 2), r1(3, 2);
  r0 << 1, 0, 1, 2, 1, -1;
  r1 << 0, 1, 0, 0, 0, 1;
  Eigen::VectorXd s = disagreement_scores(r0, r1);
  EXPECT_NEAR(s(0), 0.0, 1e-12);
  // Pair 1 by hand: p = sigmoid(R0 - R1) per member = sigmoid(-1), sigmoid(2), sigmoid(-2).
  auto sig = [](double x) { return 1 / (1 + std::exp(-x)); };
  const double p[3] = {sig(-1), sig(2), sig(-2)};
  const double mean = (p[0] + p[1] + p[2]) / 3;
  double var = 0;
  for (double v : p) var += (v - mean) * (v - mean) / 3;  // ddof 0
  EXPECT_NEAR(s(1), std::sqrt(var), 1e-12);
  EXPECT_NEAR(first_preferred_probability(r0, r1)(0, 0), sig(1), 1e-12);
}

TEST(QueryScores, EntropyIsMeanBinaryEntropy) {
  MemberReturns r0(2, 3), r1(2, 3);
  r0 << 0, 5, 100, 0, 5, -100;
  r1 << 0, 0, 0, 0, 0, 0;
  Eigen::VectorXd h = entropy_scores(r0, r1);
  EXPECT_NEAR(h(0), std::log(2.0), 1e-12);  // p = 0.5 for both members: maximal
  const double p = 1 / (1 + std::exp(-5.0));
  EXPECT_NEAR(h(1), -(p * std::log(p) + (1 - p) * std::log(1 - p)), 1e-12);
  EXPECT_NEAR(h(2), 0.0, 1e-30 + 1e-12);  // certain, and stable for large logits
  EXPECT_TRUE(h.allFinite());
}

TEST(QueryScores, GapIsTheDifferenceOfTheMembersMeanReturns) {
  // 2 members x 3 pairs: the members' spread does not count, only the mean returns' difference.
  MemberReturns r0(2, 3), r1(2, 3);
  r0 << 3, -2, 0.5, 1, 2, 0.5;
  r1 << 0, 0, 4, 0, 0, 0;
  const Eigen::VectorXd g = gap_scores(r0, r1);
  EXPECT_NEAR(g(0), 2.0, 1e-12);  // |2 - 0|
  EXPECT_NEAR(g(1), 0.0, 1e-12);  // members disagree (-2 vs 2), the mean says equal
  EXPECT_NEAR(g(2), 1.5, 1e-12);  // |0.5 - 2|: the second segment better counts as well
  MemberReturns one0(1, 2), one1(1, 2);  // one member (QPA's E = 1)
  one0 << 1, -3;
  one1 << 0, 0;
  EXPECT_NEAR(gap_scores(one0, one1)(1), 3.0, 1e-12);
  EXPECT_THROW(gap_scores(r0, one1), std::invalid_argument);
}

TEST(QueryScores, TopKAndBadInput) {
  Eigen::VectorXd s(5);
  s << 0.1, 0.9, 0.5, 0.9, 0.0;
  EXPECT_EQ(top_k(s, 3), (std::vector<int>{1, 3, 2}));
  EXPECT_THROW(top_k(s, 6), std::invalid_argument);
  MemberReturns a(3, 2), b(3, 3);
  a.setZero();
  b.setZero();
  EXPECT_THROW(disagreement_scores(a, b), std::invalid_argument);
  a(0, 0) = NAN;
  EXPECT_THROW(entropy_scores(a, a), std::invalid_argument);
}

TEST(KCenter, PicksFarthestFromLabelledAndSelected) {
  // 1-D points; labelled at 0. Candidates 1, 2, 10, 11, 5.
  Matrix c(5, 1), e(1, 1);
  c << 1, 2, 10, 11, 5;
  e << 0;
  // First: 11 (farthest from 0). Then min-dist: 1->1, 2->2, 10->1, 5->5 => 5. Then 2 (2 vs 1, 1).
  EXPECT_EQ(k_center_greedy(c, e, 3), (std::vector<int>{3, 4, 1}));
  // Without labelled pairs the first pick is candidate 0, then the farthest from it.
  EXPECT_EQ(k_center_greedy(c, Matrix(0, 1), 2), (std::vector<int>{0, 3}));
  EXPECT_THROW(k_center_greedy(c, Matrix(1, 2), 1), std::invalid_argument);
  EXPECT_THROW(k_center_greedy(c, e, 6), std::invalid_argument);
}

TEST(SelectQueries, SchemesAndCandidateCounts) {
  EXPECT_EQ(candidate_count(QueryScheme::kUniform, 10), 10);
  EXPECT_EQ(candidate_count(QueryScheme::kDisagreement, 10), 100);
  EXPECT_EQ(parse_query_scheme("1"), QueryScheme::kDisagreement);
  EXPECT_EQ(parse_query_scheme("kcenter_entropy"), QueryScheme::kKCenterEntropy);
  EXPECT_EQ(to_string(parse_query_scheme("kcenter")), "kcenter");
  EXPECT_THROW(parse_query_scheme("best"), std::invalid_argument);
  EXPECT_EQ(parse_query_scheme("gap"), QueryScheme::kGap);
  EXPECT_THROW(parse_query_scheme("6"), std::invalid_argument) << "gap has no reference feed_type number";
  EXPECT_EQ(candidate_count(QueryScheme::kGap, 10), 100);

  // 4 candidates, 3 members: pair 2 disagrees most, then pair 0.
  MemberReturns r0(3, 4), r1 = MemberReturns::Zero(3, 4);
  r0 << 1, 0, 3, 0.1, -1, 0, -3, 0.1, 0, 0, 0, 0.1;
  SelectionInput in;
  in.num_queries = 2;
  in.returns_first = &r0;
  in.returns_second = &r1;
  in.scheme = QueryScheme::kDisagreement;
  EXPECT_EQ(select_queries(in, 4), (std::vector<int>{2, 0}));
  in.scheme = QueryScheme::kUniform;
  EXPECT_EQ(select_queries(in, 4), (std::vector<int>{0, 1}));
  in.scheme = QueryScheme::kEntropy;
  // Entropy is largest for returns closest to equal: pair 1 (0 vs 0) then pair 3 (0.1 vs 0).
  EXPECT_EQ(select_queries(in, 4), (std::vector<int>{1, 3}));
  // Gap: the members' mean returns differ only for pair 3 (0.1); the ties (0) go to the lower index.
  in.scheme = QueryScheme::kGap;
  EXPECT_EQ(select_queries(in, 4), (std::vector<int>{3, 0}));

  // k-center + disagreement: top half by disagreement = {2, 0}, then k-center among them.
  Matrix features(4, 1), labelled(1, 1);
  features << 0.5, 100, 10, 50;
  labelled << 0;
  in.candidate_features = &features;
  in.labelled_features = &labelled;
  in.num_queries = 1;
  in.scheme = QueryScheme::kKCenterDisagreement;
  EXPECT_EQ(select_queries(in, 4), (std::vector<int>{2}));
  in.scheme = QueryScheme::kKCenter;
  EXPECT_EQ(select_queries(in, 4), (std::vector<int>{1}));
  in.labelled_features = nullptr;
  EXPECT_THROW(select_queries(in, 4), std::invalid_argument);
}

}  // namespace
}  // namespace surf::reward
