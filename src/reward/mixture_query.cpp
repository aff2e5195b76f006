#include "surf/reward/mixture_query.h"

#include <cmath>
#include <utility>

#include "surf/common/check.h"

namespace surf::reward {

void MixtureQueryConfig::validate() const {
  require(std::isfinite(kappa) && kappa >= 0 && kappa <= 1, str("mixture query: kappa must be in [0, 1], got ", kappa));
}

int out_of_distribution_pairs(double kappa, int num_queries) {
  require(num_queries >= 0, str("mixture query: num_queries must be >= 0, got ", num_queries));
  require(std::isfinite(kappa) && kappa >= 0 && kappa <= 1, str("mixture query: kappa must be in [0, 1], got ", kappa));
  // 0.29 * 100 is 28.999999999999996 in double; the tolerance keeps such products on their integer.
  return static_cast<int>(std::floor(kappa * num_queries + 1e-9));
}

void StepUncertaintyCache::set_episode(int64_t episode, std::vector<float> values) {
  for (size_t t = 0; t < values.size(); ++t) {
    require(std::isfinite(values[t]) && values[t] >= 0.0f && values[t] <= 1.0f,
            str("uncertainty cache: episode ", episode, " step ", t, " has M = ", values[t], ", outside [0, 1]"));
  }
  steps_[episode] = std::move(values);
}

void StepUncertaintyCache::drop_before(int64_t first_kept) {
  steps_.erase(steps_.begin(), steps_.lower_bound(first_kept));
}

double StepUncertaintyCache::segment_score(const SegmentRef& segment, int length) const {
  require(length > 0, str("uncertainty cache: segment length must be > 0, got ", length));
  const auto found = steps_.find(segment.episode);
  require(found != steps_.end(), str("uncertainty cache: episode ", segment.episode, " is not cached"));
  const std::vector<float>& m = found->second;
  require(segment.start >= 0 && segment.start + length <= static_cast<int64_t>(m.size()),
          str("uncertainty cache: segment [", segment.start, ", ", segment.start + length, ") of episode ",
              segment.episode, " is outside its ", m.size(), " steps"));
  double sum = 0;
  for (int64_t t = segment.start; t < segment.start + length; ++t) sum += m[static_cast<size_t>(t)];
  return 1.0 - sum / length;
}

std::vector<double> StepUncertaintyCache::segment_scores(const std::vector<SegmentRef>& segments, int length) const {
  std::vector<double> out;
  out.reserve(segments.size());
  for (const SegmentRef& s : segments) out.push_back(segment_score(s, length));
  return out;
}

std::vector<SegmentRef> StepUncertaintyCache::all_segments(int length) const {
  require(length > 0, str("uncertainty cache: segment length must be > 0, got ", length));
  std::vector<SegmentRef> out;
  for (const auto& [episode, m] : steps_) {
    // The store's sampler draws starts in {0 .. T - L - 1} (T - L itself never), so MDQ sees the same cuts.
    for (int64_t start = 0; start + length < static_cast<int64_t>(m.size()); ++start) out.push_back({episode, start});
  }
  return out;
}

namespace {

// Draws one index with probability ∝ weight among the unused ones (uniform if they all weigh 0).
int draw(const std::vector<double>& weight, const std::vector<char>& used, Rng& rng) {
  double total = 0;
  int available = 0;
  for (size_t i = 0; i < weight.size(); ++i) {
    if (used[i]) continue;
    total += weight[i];
    ++available;
  }
  require(available > 0, "mixture query: ran out of candidate segments");
  if (total > 0) {
    const double u = rng.uniform(0.0, total);
    double acc = 0;
    int last = -1;
    for (size_t i = 0; i < weight.size(); ++i) {
      if (used[i] || weight[i] <= 0) continue;
      acc += weight[i];
      last = static_cast<int>(i);
      if (u < acc) return last;
    }
    return last;  // u within rounding of the total
  }
  int k = static_cast<int>(rng.integer(0, available - 1));
  for (size_t i = 0; i < weight.size(); ++i) {
    if (used[i]) continue;
    if (k-- == 0) return static_cast<int>(i);
  }
  return -1;  // unreachable: k < available
}

// The index-level MDQ shared by both interfaces: pairs of candidate indices, P_out pairs first.
std::vector<std::pair<int, int>> select_pairs(const std::vector<double>& scores, int num_queries,
                                              const MixtureQueryConfig& config, Rng& rng, int& out_count) {
  config.validate();
  require(num_queries >= 0, str("mixture query: num_queries must be >= 0, got ", num_queries));
  const size_t n = scores.size();
  const size_t needed = config.with_replacement ? 2 : 2 * static_cast<size_t>(num_queries);
  require(num_queries == 0 || n >= needed,
          str("mixture query: ", n, " candidate segments for ", num_queries, " pairs (need ", needed,
              config.with_replacement ? ", with replacement)" : ", without replacement)"));
  std::vector<double> w_in(n), w_out(n);
  for (size_t i = 0; i < n; ++i) {
    require(std::isfinite(scores[i]) && scores[i] >= 0 && scores[i] <= 1,
            str("mixture query: candidate ", i, " has score ", scores[i], ", outside [0, 1]"));
    w_in[i] = scores[i];
    w_out[i] = 1.0 - scores[i];
  }
  out_count = out_of_distribution_pairs(config.kappa, num_queries);
  std::vector<char> used(n, 0);
  std::vector<std::pair<int, int>> pairs;
  pairs.reserve(static_cast<size_t>(num_queries));
  for (int q = 0; q < num_queries; ++q) {
    const std::vector<double>& w = q < out_count ? w_out : w_in;
    const int a = draw(w, used, rng);
    used[static_cast<size_t>(a)] = 1;
    const int b = draw(w, used, rng);
    if (config.with_replacement) {
      used[static_cast<size_t>(a)] = 0;  // only this pair excludes its first segment
    } else {
      used[static_cast<size_t>(b)] = 1;
    }
    pairs.emplace_back(a, b);
  }
  return pairs;
}

}  // namespace

MixtureQueries mixture_queries(const std::vector<SegmentRef>& candidates, const std::vector<double>& scores,
                               int num_queries, const MixtureQueryConfig& config, Rng& rng) {
  require(candidates.size() == scores.size(),
          str("mixture query: ", candidates.size(), " candidates but ", scores.size(), " scores"));
  MixtureQueries out;
  for (const auto& [a, b] : select_pairs(scores, num_queries, config, rng, out.out_of_distribution)) {
    const SegmentRef& x = candidates[static_cast<size_t>(a)];
    const SegmentRef& y = candidates[static_cast<size_t>(b)];
    out.pairs.push_back(PairOrigin{x.episode, x.start, y.episode, y.start});
  }
  return out;
}

SegmentPairs mixture_queries_from_pairs(const SegmentPairs& candidates, const Eigen::VectorXf& uncertainty_first,
                                        const Eigen::VectorXf& uncertainty_second, int num_queries,
                                        const MixtureQueryConfig& config, Rng& rng, int* out_of_distribution) {
  candidates.validate();
  const int n = candidates.size(), length = candidates.length;
  require(uncertainty_first.size() == candidates.first.rows() && uncertainty_second.size() == candidates.second.rows(),
          str("mixture query: ", uncertainty_first.size(), " / ", uncertainty_second.size(),
              " per-step uncertainties for ", candidates.first.rows(), " rows per side"));
  // Candidate k < n is the first segment of pair k, k >= n the second segment of pair k - n.
  std::vector<double> scores(2 * static_cast<size_t>(n));
  for (int k = 0; k < 2 * n; ++k) {
    const Eigen::VectorXf& m = k < n ? uncertainty_first : uncertainty_second;
    const auto steps = m.segment(static_cast<int64_t>(k % n) * length, length);
    require(steps.allFinite() && steps.minCoeff() >= 0.0f && steps.maxCoeff() <= 1.0f,
            str("mixture query: per-step uncertainty of candidate ", k, " is outside [0, 1]"));
    scores[static_cast<size_t>(k)] = 1.0 - static_cast<double>(steps.sum()) / length;
  }
  int out_count = 0;
  const auto chosen = select_pairs(scores, num_queries, config, rng, out_count);
  if (out_of_distribution) *out_of_distribution = out_count;
  const bool origins = candidates.origins.size() == static_cast<size_t>(n);
  SegmentPairs out(num_queries, length, candidates.feature_dim);
  // Copies candidate k into side `side` (0 first, 1 second) of output pair q; returns its (episode, start).
  auto place = [&](int k, int q, int side) {
    const int pair = k % n;
    const bool from_first = k < n;
    const Matrix& features = from_first ? candidates.first : candidates.second;
    const Matrix& rewards = from_first ? candidates.reward_first : candidates.reward_second;
    (side == 0 ? out.first : out.second).middleRows(int64_t(q) * length, length) =
        features.middleRows(int64_t(pair) * length, length);
    (side == 0 ? out.reward_first : out.reward_second).row(q) = rewards.row(pair);
    if (!origins) return std::pair<int64_t, int64_t>{0, 0};
    const PairOrigin& o = candidates.origins[static_cast<size_t>(pair)];
    return from_first ? std::pair<int64_t, int64_t>{o.episode_first, o.start_first}
                      : std::pair<int64_t, int64_t>{o.episode_second, o.start_second};
  };
  for (int q = 0; q < num_queries; ++q) {
    const auto a = place(chosen[static_cast<size_t>(q)].first, q, 0);
    const auto b = place(chosen[static_cast<size_t>(q)].second, q, 1);
    if (origins) out.origins.push_back(PairOrigin{a.first, a.second, b.first, b.second});
  }
  return out;
}

}  // namespace surf::reward
