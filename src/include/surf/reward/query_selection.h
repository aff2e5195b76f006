// Query selection schemes (spec §3.2, B-Pref feed_type 0..5). The scores work on per-member predicted segment
// returns given as plain matrices, so they are independent of the network code.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "surf/common/rng.h"
#include "surf/reward/segment_pairs.h"

namespace surf::reward {

enum class QueryScheme {
  kUniform = 0,
  kDisagreement = 1,  // used by PEBBLE and SURF in the paper
  kEntropy = 2,
  kKCenter = 3,
  kKCenterDisagreement = 4,
  kKCenterEntropy = 5,
  // Ours, not B-Pref's: the pairs whose predicted returns differ most (issue 18 item 5: the walker runs that
  // learnt to walk had asked queries with larger true-reward gaps; this asks for them on purpose).
  kGap = 6,
};

// "uniform" | "disagreement" | "entropy" | "kcenter" | "kcenter_disagreement" | "kcenter_entropy" | "gap", or
// the reference's feed_type number "0".."5" (gap has no number: it is not one of the reference's).
QueryScheme parse_query_scheme(const std::string& text);
std::string to_string(QueryScheme scheme);

// Candidates to draw for M queries: M for uniform, large_batch * M (reference: 10) otherwise.
int candidate_count(QueryScheme scheme, int num_queries, int large_batch = 10);

// Per-member segment returns: [members, n] for the first and the second segments.
using MemberReturns = Eigen::MatrixXd;

// P_i[sigma^0 > sigma^1] = softmax([R0, R1])[0] per member and pair, [members, n].
Eigen::MatrixXd first_preferred_probability(const MemberReturns& first, const MemberReturns& second);
// Population std (ddof 0) over members of P_i[sigma^0 > sigma^1], per pair.
Eigen::VectorXd disagreement_scores(const MemberReturns& first, const MemberReturns& second);
// Mean over members of the binary entropy -sum p log p of the pair's preference distribution, per pair.
Eigen::VectorXd entropy_scores(const MemberReturns& first, const MemberReturns& second);
// |mean over members of R0 - mean over members of R1| per pair: how clearly the model tells the pair apart
// (works with one member, unlike disagreement).
Eigen::VectorXd gap_scores(const MemberReturns& first, const MemberReturns& second);

// Indices of the k largest scores, largest first (ties: lower index first).
std::vector<int> top_k(const Eigen::VectorXd& scores, int k);

// Greedy k-center: repeatedly picks the candidate whose L2 distance to the nearest of {existing rows} and
// {already picked candidates} is largest, k times. candidates [n, F], existing [m, F] (m may be 0: the first
// pick is then candidate 0). Returns indices into candidates in pick order.
std::vector<int> k_center_greedy(const Matrix& candidates, const Matrix& existing, int k);

struct SelectionInput {
  QueryScheme scheme = QueryScheme::kDisagreement;
  int num_queries = 0;  // M
  // For score-based schemes: per-member returns of every candidate (full segments).
  const MemberReturns* returns_first = nullptr;
  const MemberReturns* returns_second = nullptr;
  // For k-center schemes: state features of the candidates and of all labelled pairs so far.
  const Matrix* candidate_features = nullptr;
  const Matrix* labelled_features = nullptr;
};

// Indices (into the candidate batch) of the M selected queries. Uniform keeps the first M candidates (they are
// already a uniform draw). k-center + score keeps the top 50 % by score first, then runs k-center on those.
std::vector<int> select_queries(const SelectionInput& input, int num_candidates);

}  // namespace surf::reward
