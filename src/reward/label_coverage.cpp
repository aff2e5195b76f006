#include "surf/reward/label_coverage.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "surf/common/check.h"
#include "surf/reward/episode_store.h"
#include "surf/reward/pair_store.h"

namespace surf::reward {

using nn::Matrix;

double mean_nearest_distance(const Matrix& recent, const Matrix& labelled) {
  constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
  if (recent.rows() == 0 || labelled.rows() == 0) return kNan;
  require(recent.cols() == labelled.cols(), str("mean_nearest_distance: ", recent.cols(), " vs ", labelled.cols(),
                                                " dimensions"));
  // Scale by the recent states' std; keep the dimensions that vary.
  const Eigen::RowVectorXd mean = recent.cast<double>().colwise().mean();
  const Eigen::RowVectorXd var = (recent.cast<double>().rowwise() - mean).array().square().colwise().mean();
  std::vector<int> dims;
  for (int j = 0; j < var.size(); ++j)
    if (var[j] > 1e-12) dims.push_back(j);
  if (dims.empty()) return kNan;
  const int d = static_cast<int>(dims.size());
  auto normalised = [&](const Matrix& x) {
    Matrix out(x.rows(), d);
    for (int k = 0; k < d; ++k)
      out.col(k) = ((x.col(dims[k]).cast<double>().array() - mean[dims[k]]) / std::sqrt(var[dims[k]])).cast<float>();
    return out;
  };
  const Matrix a = normalised(recent), b = normalised(labelled);
  const Eigen::VectorXf a2 = a.rowwise().squaredNorm();
  Eigen::VectorXf nearest = Eigen::VectorXf::Constant(a.rows(), std::numeric_limits<float>::infinity());
  // |a - b|^2 = |a|^2 + |b|^2 - 2 a.b, in blocks of labelled rows so the product matrix stays small.
  constexpr int64_t kBlock = 2048;
  for (int64_t start = 0; start < b.rows(); start += kBlock) {
    const int64_t rows = std::min<int64_t>(kBlock, b.rows() - start);
    const auto block = b.middleRows(start, rows);
    const Eigen::RowVectorXf b2 = block.rowwise().squaredNorm().transpose();
    const Matrix cross = a * block.transpose();
    for (int64_t i = 0; i < a.rows(); ++i) {
      const float best = ((-2.0f * cross.row(i)).array() + b2.array()).minCoeff() + a2[i];
      nearest[i] = std::min(nearest[i], best);
    }
  }
  double total = 0;
  for (int64_t i = 0; i < a.rows(); ++i) total += std::sqrt(std::max(0.0, static_cast<double>(nearest[i]) / d));
  return total / static_cast<double>(a.rows());
}

double label_distance(const EpisodeStore& episodes, const PairStore& labelled, int episodes_back, int max_states) {
  require(episodes_back > 0 && max_states > 0, "label_distance: episodes_back and max_states must be > 0");
  const int obs = episodes.obs_dim();
  const int n = episodes.num_episodes(), first = std::max(0, n - episodes_back);
  int64_t steps = 0;
  for (int i = first; i < n; ++i) steps += episodes.episode_length(i);
  const int64_t stride = std::max<int64_t>(1, (steps + max_states - 1) / max_states);
  Matrix recent(std::min<int64_t>(steps, (steps + stride - 1) / stride), obs);
  int64_t row = 0, index = 0;
  for (int i = first; i < n; ++i) {
    const Matrix f = episodes.episode_features(i);
    for (int64_t t = 0; t < f.rows(); ++t, ++index)
      if (index % stride == 0 && row < recent.rows()) recent.row(row++) = f.row(t).head(obs);
  }
  recent.conservativeResize(row, obs);
  const int length = labelled.length(), features = labelled.feature_dim();
  Matrix states(labelled.size() * 2 * length, obs);
  for (int64_t p = 0; p < labelled.size(); ++p)
    for (int which = 0; which < 2; ++which) {
      const float* seg = labelled.segment(p, which);
      for (int t = 0; t < length; ++t)
        states.row((p * 2 + which) * length + t) = Eigen::Map<const Eigen::RowVectorXf>(seg + t * features, obs);
    }
  return mean_nearest_distance(recent, states);
}

}  // namespace surf::reward
