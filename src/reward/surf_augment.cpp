#include "surf/reward/surf_augment.h"

#include <cmath>

#include "surf/common/check.h"

namespace surf::reward {

void CropConfig::validate() const {
  require(base_length > 0 && segment_length >= base_length && (segment_length - base_length) % 2 == 0,
          str("crop: segment_length ", segment_length, " must be base_length ", base_length, " + 2 * window"));
  require(crop_range >= 0 && crop_range < base_length && base_length + crop_range <= segment_length,
          str("crop: crop_range ", crop_range, " must keep H' in [1, ", segment_length, "]"));
}

CropMasks sample_crop_masks(int num_pairs, const CropConfig& config, Rng& rng) {
  config.validate();
  require(num_pairs >= 0, "crop: negative pair count");
  const int s = config.segment_length;
  CropMasks masks{Matrix::Zero(num_pairs, s), Matrix::Zero(num_pairs, s)};
  for (int i = 0; i < num_pairs; ++i) {
    const int len = static_cast<int>(rng.integer(config.base_length - config.crop_range,
                                                 config.base_length + config.crop_range));
    const int k0 = static_cast<int>(rng.integer(0, s - len));
    const int k1 = static_cast<int>(rng.integer(0, s - len));
    masks.first.row(i).segment(k0, len).setOnes();
    masks.second.row(i).segment(k1, len).setOnes();
  }
  return masks;
}

CropMasks centre_masks(int num_pairs, const CropConfig& config) {
  config.validate();
  const int w = (config.segment_length - config.base_length) / 2;
  CropMasks masks{Matrix::Zero(num_pairs, config.segment_length), Matrix::Zero(num_pairs, config.segment_length)};
  masks.first.middleCols(w, config.base_length).setOnes();
  masks.second.middleCols(w, config.base_length).setOnes();
  return masks;
}

PseudoLabels pseudo_labels(const Eigen::VectorXd& returns_first, const Eigen::VectorXd& returns_second, double tau) {
  require(returns_first.size() == returns_second.size(),
          str("pseudo labels: ", returns_first.size(), " vs ", returns_second.size(), " returns"));
  require(returns_first.allFinite() && returns_second.allFinite(), "pseudo labels: returns contain NaN / inf");
  require(tau >= 0.5 && tau <= 1.0, str("pseudo labels: tau must be in [0.5, 1], got ", tau));
  const int n = static_cast<int>(returns_first.size());
  PseudoLabels out;
  out.labels.resize(n);
  out.confident = Eigen::VectorXf::Zero(n);
  for (int i = 0; i < n; ++i) {
    const double d = returns_second(i) - returns_first(i);
    out.labels[i] = d > 0 ? 1 : 0;
    const double p_max = 1.0 / (1.0 + std::exp(-std::abs(d)));  // max of the two-class softmax
    if (p_max >= tau) {
      out.confident(i) = 1.0f;
      ++out.num_confident;
    }
  }
  return out;
}

void augment_states(Matrix& features, int length, int obs_dim, const StateAugmentationConfig& config, Rng& rng) {
  require(length > 0 && features.rows() % length == 0,
          str("augment: ", features.rows(), " rows is not a multiple of the segment length ", length));
  require(obs_dim > 0 && obs_dim <= features.cols(), str("augment: obs_dim ", obs_dim, " of ", features.cols()));
  const int64_t segments = features.rows() / length;
  switch (config.kind) {
    case StateAugmentation::kNone:
      return;
    case StateAugmentation::kRandomAmplitudeScaling:
      require(config.scale_lo > 0 && config.scale_lo <= config.scale_hi, "augment: need 0 < scale_lo <= scale_hi");
      for (int64_t s = 0; s < segments; ++s) {
        const float z = static_cast<float>(rng.uniform(config.scale_lo, config.scale_hi));
        features.block(s * length, 0, length, obs_dim) *= z;
      }
      return;
    case StateAugmentation::kGaussianNoise:
      require(config.noise_stddev >= 0, "augment: noise_stddev must be >= 0");
      for (int64_t r = 0; r < features.rows(); ++r)
        for (int c = 0; c < obs_dim; ++c) features(r, c) += static_cast<float>(rng.normal(0.0, config.noise_stddev));
      return;
  }
}

}  // namespace surf::reward
