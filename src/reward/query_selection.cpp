// GCC 12 reports a false -Wmaybe-uninitialized inside Eigen's AVX-512 GEMM kernel used by the k-center distances.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include "surf/reward/query_selection.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "surf/common/check.h"
#include "surf/common/enum_names.h"

namespace surf::reward {

namespace {
// In the reference's feed_type order: the index is also accepted as a name (0..5).
constexpr EnumTable<QueryScheme, 7> kSchemes = {{{QueryScheme::kUniform, "uniform"},
                                                 {QueryScheme::kDisagreement, "disagreement"},
                                                 {QueryScheme::kEntropy, "entropy"},
                                                 {QueryScheme::kKCenter, "kcenter"},
                                                 {QueryScheme::kKCenterDisagreement, "kcenter_disagreement"},
                                                 {QueryScheme::kKCenterEntropy, "kcenter_entropy"},
                                                 {QueryScheme::kGap, "gap"}}};
constexpr size_t kReferenceSchemes = 6;  // feed_type 0..5; gap is ours
}  // namespace

QueryScheme parse_query_scheme(const std::string& text) {
  for (size_t i = 0; i < kSchemes.size(); ++i)
    if (text == kSchemes[i].second || (i < kReferenceSchemes && text == std::to_string(i))) return kSchemes[i].first;
  throw std::invalid_argument("unknown query scheme '" + text + "' (" + enum_names(kSchemes) + "|0.." +
                              std::to_string(kReferenceSchemes - 1) + ")");
}

std::string to_string(QueryScheme scheme) { return enum_name(kSchemes, scheme); }

int candidate_count(QueryScheme scheme, int num_queries, int large_batch) {
  require(num_queries >= 0 && large_batch >= 1, "candidate_count: num_queries >= 0 and large_batch >= 1");
  return scheme == QueryScheme::kUniform ? num_queries : num_queries * large_batch;
}

namespace {
void check_returns(const MemberReturns& first, const MemberReturns& second) {
  require(first.rows() == second.rows() && first.cols() == second.cols() && first.rows() > 0,
          str("query scores: member returns must have the same [members, n] shape, got [", first.rows(), " x ",
              first.cols(), "] and [", second.rows(), " x ", second.cols(), "]"));
  require(first.allFinite() && second.allFinite(), "query scores: member returns contain NaN / inf");
}
}  // namespace

Eigen::MatrixXd first_preferred_probability(const MemberReturns& first, const MemberReturns& second) {
  check_returns(first, second);
  // softmax([a, b])[0] = 1 / (1 + exp(b - a)), computed stably.
  return (second - first).unaryExpr([](double d) { return d > 0 ? std::exp(-d) / (1.0 + std::exp(-d)) : 1.0 / (1.0 + std::exp(d)); });
}

Eigen::VectorXd disagreement_scores(const MemberReturns& first, const MemberReturns& second) {
  const Eigen::MatrixXd p = first_preferred_probability(first, second);
  Eigen::VectorXd out(p.cols());
  for (int64_t j = 0; j < p.cols(); ++j) {
    double mean = 0.0, var = 0.0;
    for (int64_t i = 0; i < p.rows(); ++i) mean += p(i, j);
    mean /= double(p.rows());
    for (int64_t i = 0; i < p.rows(); ++i) var += (p(i, j) - mean) * (p(i, j) - mean);
    out(j) = std::sqrt(var / double(p.rows()));  // population std (ddof 0), as numpy's default
  }
  return out;
}

Eigen::VectorXd entropy_scores(const MemberReturns& first, const MemberReturns& second) {
  check_returns(first, second);
  Eigen::VectorXd out = Eigen::VectorXd::Zero(first.cols());
  for (int64_t j = 0; j < first.cols(); ++j) {
    for (int64_t i = 0; i < first.rows(); ++i) {
      // log-softmax of the two logits, stable for large return differences.
      const double a = first(i, j), b = second(i, j), m = std::max(a, b);
      const double lse = m + std::log(std::exp(a - m) + std::exp(b - m));
      const double la = a - lse, lb = b - lse;
      out(j) -= std::exp(la) * la + std::exp(lb) * lb;
    }
    out(j) /= double(first.rows());
  }
  return out;
}

Eigen::VectorXd gap_scores(const MemberReturns& first, const MemberReturns& second) {
  check_returns(first, second);
  return (first.colwise().mean() - second.colwise().mean()).cwiseAbs().transpose();
}

std::vector<int> top_k(const Eigen::VectorXd& scores, int k) {
  require(k >= 0 && k <= scores.size(), str("top_k: k = ", k, " with ", scores.size(), " scores"));
  std::vector<int> order(scores.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return scores(a) > scores(b); });
  order.resize(k);
  return order;
}

std::vector<int> k_center_greedy(const Matrix& candidates, const Matrix& existing, int k) {
  const int64_t n = candidates.rows();
  require(k >= 0 && k <= n, str("k-center: cannot pick ", k, " of ", n, " candidates"));
  require(existing.rows() == 0 || existing.cols() == candidates.cols(),
          str("k-center: feature dims differ: candidates ", candidates.cols(), ", existing ", existing.cols()));
  require(candidates.allFinite() && existing.allFinite(), "k-center: features contain NaN / inf");
  // Squared distances in double via ||x||^2 + ||y||^2 - 2 x.y, in chunks of existing rows.
  const Eigen::MatrixXd c = candidates.cast<double>();
  const Eigen::VectorXd c_norm = c.rowwise().squaredNorm();
  Eigen::VectorXd min_dist = Eigen::VectorXd::Constant(n, std::numeric_limits<double>::infinity());
  constexpr int64_t kChunk = 1024;
  for (int64_t start = 0; start < existing.rows(); start += kChunk) {
    const int64_t rows = std::min(kChunk, existing.rows() - start);
    const Eigen::MatrixXd e = existing.middleRows(start, rows).cast<double>();
    const Eigen::VectorXd e_norm = e.rowwise().squaredNorm();
    const Eigen::MatrixXd cross = c * e.transpose();
    for (int64_t i = 0; i < n; ++i)
      for (int64_t j = 0; j < rows; ++j)
        min_dist(i) = std::min(min_dist(i), c_norm(i) + e_norm(j) - 2.0 * cross(i, j));
  }
  std::vector<int> picked;
  std::vector<bool> taken(n, false);
  for (int count = 0; count < k; ++count) {
    int best = -1;
    for (int64_t i = 0; i < n; ++i)
      if (!taken[i] && (best < 0 || min_dist(i) > min_dist(best))) best = static_cast<int>(i);
    picked.push_back(best);
    taken[best] = true;
    for (int64_t i = 0; i < n; ++i) min_dist(i) = std::min(min_dist(i), (c.row(i) - c.row(best)).squaredNorm());
  }
  return picked;
}

std::vector<int> select_queries(const SelectionInput& input, int num_candidates) {
  const int m = input.num_queries;
  require(m >= 0 && m <= num_candidates, str("select_queries: ", m, " queries from ", num_candidates, " candidates"));
  auto scores = [&](QueryScheme score) {
    require(input.returns_first && input.returns_second,
            str("select_queries: scheme ", to_string(input.scheme), " needs the members' returns"));
    require(input.returns_first->cols() == num_candidates,
            str("select_queries: returns for ", input.returns_first->cols(), " pairs, ", num_candidates,
                " candidates"));
    if (score == QueryScheme::kGap) return gap_scores(*input.returns_first, *input.returns_second);
    return score == QueryScheme::kEntropy ? entropy_scores(*input.returns_first, *input.returns_second)
                                          : disagreement_scores(*input.returns_first, *input.returns_second);
  };
  auto k_center_on = [&](const std::vector<int>& pool) {
    require(input.candidate_features && input.labelled_features,
            str("select_queries: scheme ", to_string(input.scheme), " needs state features"));
    require(input.candidate_features->rows() == num_candidates,
            str("select_queries: features for ", input.candidate_features->rows(), " pairs, ", num_candidates,
                " candidates"));
    Matrix pool_features(pool.size(), input.candidate_features->cols());
    for (size_t i = 0; i < pool.size(); ++i) pool_features.row(i) = input.candidate_features->row(pool[i]);
    std::vector<int> picked = k_center_greedy(pool_features, *input.labelled_features, m);
    for (int& i : picked) i = pool[i];
    return picked;
  };
  std::vector<int> all(num_candidates);
  std::iota(all.begin(), all.end(), 0);
  switch (input.scheme) {
    case QueryScheme::kUniform:
      return std::vector<int>(all.begin(), all.begin() + m);
    case QueryScheme::kDisagreement:
    case QueryScheme::kEntropy:
    case QueryScheme::kGap:
      return top_k(scores(input.scheme), m);
    case QueryScheme::kKCenter:
      return k_center_on(all);
    case QueryScheme::kKCenterDisagreement:
    case QueryScheme::kKCenterEntropy: {
      const int half = std::max(m, num_candidates / 2);
      return k_center_on(top_k(
          scores(input.scheme == QueryScheme::kKCenterEntropy ? QueryScheme::kEntropy : QueryScheme::kDisagreement),
          half));
    }
  }
  throw std::invalid_argument("select_queries: unknown scheme");
}

}  // namespace surf::reward
