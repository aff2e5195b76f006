#include "surf/reward/qpa_crops.h"

#include "surf/common/check.h"

namespace surf::reward {

void QpaCropConfig::validate() const {
  require(window_steps > 15, str("qpa crops: the labelled window must be > 15 steps, got ", window_steps));
  require(window_start >= 0 && window_start + window_steps <= segment_length,
          str("qpa crops: window [", window_start, ", +", window_steps, ") outside stored segments of ",
              segment_length));
  require(crops > 0, str("qpa crops: crops per pair must be > 0, got ", crops));
}

std::vector<QpaCrop> sample_qpa_crops(int num_pairs, const QpaCropConfig& config, Rng& rng) {
  config.validate();
  require(num_pairs >= 0, "qpa crops: negative pair count");
  std::vector<QpaCrop> out(static_cast<size_t>(num_pairs) * config.crops);
  for (QpaCrop& crop : out) {
    crop.length = static_cast<int>(rng.integer(config.min_length(), config.max_length()));
    const int last = config.window_steps - crop.length;  // k in {0 .. H - L}
    crop.start_first = config.window_start + static_cast<int>(rng.integer(0, last));
    crop.start_second = config.window_start + static_cast<int>(rng.integer(0, last));
  }
  return out;
}

void qpa_crop_returns(const Eigen::Ref<const Matrix>& step_first, const Eigen::Ref<const Matrix>& step_second,
                      const std::vector<QpaCrop>& crops, int crops_per_pair, Eigen::VectorXd& r0,
                      Eigen::VectorXd& r1) {
  require(crops_per_pair > 0 && step_first.rows() == step_second.rows() && step_first.cols() == step_second.cols() &&
              int64_t(crops.size()) == step_first.rows() * crops_per_pair,
          str("qpa crop returns: ", crops.size(), " crops for ", step_first.rows(), " pairs x ", crops_per_pair));
  const int64_t n = static_cast<int64_t>(crops.size());
  r0.setZero(n);
  r1.setZero(n);
  for (int64_t j = 0; j < n; ++j) {
    const QpaCrop& c = crops[j];
    const int64_t pair = j / crops_per_pair;
    require(c.start_first >= 0 && c.start_second >= 0 && c.start_first + c.length <= step_first.cols() &&
                c.start_second + c.length <= step_first.cols(),
            "qpa crop returns: a crop reaches outside its segment");
    for (int t = 0; t < c.length; ++t) {
      r0(j) += step_first(pair, c.start_first + t);
      r1(j) += step_second(pair, c.start_second + t);
    }
  }
}

void qpa_crop_backward(const Eigen::VectorXd& grad_r0, const Eigen::VectorXd& grad_r1,
                       const std::vector<QpaCrop>& crops, int crops_per_pair, double scale,
                       Eigen::Ref<Matrix> grad_first, Eigen::Ref<Matrix> grad_second) {
  const int64_t n = static_cast<int64_t>(crops.size());
  require(crops_per_pair > 0 && grad_r0.size() == n && grad_r1.size() == n &&
              grad_first.rows() * crops_per_pair == n && grad_second.rows() == grad_first.rows() &&
              grad_second.cols() == grad_first.cols(),
          "qpa crop backward: sizes do not match");
  grad_first.setZero();
  grad_second.setZero();
  for (int64_t j = 0; j < n; ++j) {
    const QpaCrop& c = crops[j];
    const int64_t pair = j / crops_per_pair;
    const float g0 = static_cast<float>(scale * grad_r0(j)), g1 = static_cast<float>(scale * grad_r1(j));
    grad_first.row(pair).segment(c.start_first, c.length).array() += g0;
    grad_second.row(pair).segment(c.start_second, c.length).array() += g1;
  }
}

}  // namespace surf::reward
