#include "surf/reward/preference_score.h"

#include <cmath>
#include <vector>

#include "surf/common/check.h"

namespace surf::reward {

namespace {

// Draws batches of pairs with `draw` until `count` pairs with unequal true returns are kept, in draw order.
// `what` names the caller in errors.
template <typename Draw>
HeldOutPairs ordered_pairs(int count, int length, int feature_dim, const char* what, Draw draw) {
  require(count > 0, str(what, ": count must be positive"));
  HeldOutPairs out;
  out.pairs = SegmentPairs(0, length, feature_dim);
  int draws = 0;
  while (out.pairs.size() < count) {
    // Only identical segments (or constant rewards) tie exactly; give up rather than loop for ever.
    require(++draws <= 100, str(what, ": every drawn pair has equal true returns (constant rewards?)"));
    const SegmentPairs batch = draw();
    std::vector<int> keep;
    for (int i = 0; i < batch.size() && out.pairs.size() + static_cast<int>(keep.size()) < count; ++i) {
      const double r0 = batch.reward_first.row(i).cast<double>().sum();
      const double r1 = batch.reward_second.row(i).cast<double>().sum();
      if (r0 == r1) continue;
      keep.push_back(i);
      out.second_better.push_back(r1 > r0 ? 1 : 0);
    }
    out.pairs.append(batch.select(keep));
  }
  return out;
}

}  // namespace

HeldOutPairs make_held_out_pairs(const EpisodeStore& episodes, int count, int length, Rng& rng) {
  return ordered_pairs(count, length, episodes.feature_dim(), "held-out pairs",
                       [&] { return episodes.sample_pairs(count, length, rng); });
}

HeldOutPairs make_cross_pairs(const EpisodeStore& first, const EpisodeStore& second, int count, int length,
                              Rng& rng) {
  require(first.feature_dim() == second.feature_dim(),
          str("cross pairs: the episode stores' features differ (", first.feature_dim(), " and ",
              second.feature_dim(), " per step)"));
  return ordered_pairs(count, length, first.feature_dim(), "cross pairs", [&] {
    // The first segment of pairs cut from each store: uniform over its episodes and start steps.
    SegmentPairs batch = first.sample_pairs(count, length, rng);
    const SegmentPairs other = second.sample_pairs(count, length, rng);
    batch.second = other.first;
    batch.reward_second = other.reward_first;
    batch.origins.clear();
    return batch;
  });
}

PreferenceScore score_preferences(RewardEnsemble& ensemble, const HeldOutPairs& held_out) {
  const int n = held_out.pairs.size(), length = held_out.pairs.length;
  require(n > 0 && static_cast<int>(held_out.second_better.size()) == n,
          "score_preferences: needs pairs with one true order each");
  const Eigen::VectorXf r0 = ensemble.predict(held_out.pairs.first);
  const Eigen::VectorXf r1 = ensemble.predict(held_out.pairs.second);
  auto segment_sum = [length](const Eigen::VectorXf& per_step, int pair) {
    return per_step.segment(static_cast<int64_t>(pair) * length, length).cast<double>().sum();
  };
  PreferenceScore score;
  score.pairs = n;
  int correct = 0, predicted_second = 0, true_second = 0;
  std::vector<double> predicted, truth;  // both segments of every pair
  predicted.reserve(2 * n);
  truth.reserve(2 * n);
  for (int i = 0; i < n; ++i) {
    const double p0 = segment_sum(r0, i), p1 = segment_sum(r1, i);
    correct += ((p1 > p0) ? 1 : 0) == held_out.second_better[i] ? 1 : 0;
    predicted_second += p1 > p0 ? 1 : 0;
    true_second += held_out.second_better[i];
    predicted.insert(predicted.end(), {p0, p1});
    truth.insert(truth.end(), {held_out.pairs.reward_first.row(i).cast<double>().sum(),
                               held_out.pairs.reward_second.row(i).cast<double>().sum()});
  }
  score.accuracy = static_cast<double>(correct) / n;
  score.predicted_second = static_cast<double>(predicted_second) / n;
  score.true_second = static_cast<double>(true_second) / n;
  // Pearson, two passes (no cancellation).
  double mp = 0, mt = 0;
  for (size_t k = 0; k < predicted.size(); ++k) mp += predicted[k], mt += truth[k];
  mp /= predicted.size(), mt /= truth.size();
  double cov = 0, vp = 0, vt = 0;
  for (size_t k = 0; k < predicted.size(); ++k) {
    cov += (predicted[k] - mp) * (truth[k] - mt);
    vp += (predicted[k] - mp) * (predicted[k] - mp);
    vt += (truth[k] - mt) * (truth[k] - mt);
  }
  score.return_pearson = vp > 0 && vt > 0 ? cov / std::sqrt(vp * vt) : NAN;
  return score;
}

}  // namespace surf::reward
