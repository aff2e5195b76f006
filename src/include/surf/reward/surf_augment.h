// SURF's pieces that need no network (spec §5): temporal crop masks (TDA), confidence-masked pseudo-labels
// (SSL), and the state augmentations of the paper's ablations (random amplitude scaling, Gaussian noise).
#pragma once

#include <vector>

#include <Eigen/Core>

#include "surf/common/rng.h"
#include "surf/reward/segment_pairs.h"

namespace surf::reward {

struct CropConfig {
  int segment_length = 60;  // S = H + 2w: what is stored and run through the network
  int base_length = 50;     // H: the labelled centre window
  int crop_range = 5;       // c: cropped length H' uniform in {H - c, ..., H + c}
  void validate() const;
};

// 0/1 masks over the S per-step predictions of each segment, [n, S] for the first and second segments.
struct CropMasks {
  Matrix first, second;
};

// Per pair: H' ~ U{H-c .. H+c} (one draw, shared by the two segments), then independent offsets
// k0, k1 ~ U{0 .. S - H'}; mask = 1 on [k, k + H'). Draw order per pair: H', k0, k1.
CropMasks sample_crop_masks(int num_pairs, const CropConfig& config, Rng& rng);
// Masks selecting the centre window [w, w + H) (w = (S - H) / 2) for every pair: the weak view.
CropMasks centre_masks(int num_pairs, const CropConfig& config);

struct PseudoLabels {
  std::vector<int> labels;      // argmax of softmax([R0, R1]): 1 iff R1 > R0 (ties -> 0)
  Eigen::VectorXf confident;    // 1 if max p >= tau else 0 (reference uses >=; the paper writes >)
  int num_confident = 0;
};
// From the centre-window returns of each pair (no gradient). tau in [0.5, 1].
PseudoLabels pseudo_labels(const Eigen::VectorXd& returns_first, const Eigen::VectorXd& returns_second, double tau);

enum class StateAugmentation {
  kNone,                     // SURF default: temporal crop only
  kRandomAmplitudeScaling,   // states * z, z ~ U[lo, hi] per segment (RAD's RAS; ablation, paper U[0.8, 1.2])
  kGaussianNoise,            // states + N(0, stddev^2) per element (ablation)
};

struct StateAugmentationConfig {
  StateAugmentation kind = StateAugmentation::kNone;
  float scale_lo = 0.8f, scale_hi = 1.2f;
  float noise_stddev = 0.01f;  // not given in the paper: our choice
};

// Applies the augmentation in place to the first `obs_dim` columns (states; actions untouched) of a feature
// matrix of consecutive segments of `length` rows each.
void augment_states(Matrix& features, int length, int obs_dim, const StateAugmentationConfig& config, Rng& rng);

}  // namespace surf::reward
