// QPA's data augmentation of the labelled loss (docs/beyond_surf.md; spec beyond-surf §1.3): every labelled pair
// of a minibatch becomes `crops` cropped pairs. Crop c of pair b: one length L ~ U{H-15 .. H-5} for both segments,
// independent offsets k0, k1 ~ U{0 .. H-L} inside the labelled window; its returns are the sums of the per-step
// rewards over [k, k + L) (the network runs on every stored step, the crop is a 0/1 mask). The loss is the mean
// cross-entropy over all crops with the pair's label repeated; the uncropped pair never enters it.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "surf/common/rng.h"
#include "surf/reward/segment_pairs.h"

namespace surf::reward {

struct QpaCropConfig {
  int segment_length = 50;  // S: stored steps per segment (PEBBLE 50; SURF 60)
  int window_start = 0;     // first labelled step of a stored segment (SURF: its window w)
  int window_steps = 50;    // H: the labelled steps; crops lie inside [window_start, window_start + H)
  int crops = 20;           // data_aug_ratio
  int min_length() const { return window_steps - 15; }
  int max_length() const { return window_steps - 5; }
  void validate() const;
};

struct QpaCrop {
  int length = 0;
  int start_first = 0, start_second = 0;  // in steps of the stored segment
};

// crops[b * config.crops + c] is crop c of pair b. Draw order per pair, per crop: L, k0, k1.
std::vector<QpaCrop> sample_qpa_crops(int num_pairs, const QpaCropConfig& config, Rng& rng);

// Per-crop returns from per-step rewards step_first / step_second [pairs, S]: r0(j), r1(j) for crop j.
void qpa_crop_returns(const Eigen::Ref<const Matrix>& step_first, const Eigen::Ref<const Matrix>& step_second,
                      const std::vector<QpaCrop>& crops, int crops_per_pair, Eigen::VectorXd& r0,
                      Eigen::VectorXd& r1);

// The backward of qpa_crop_returns: from dLoss/dr0, dLoss/dr1 per crop to dLoss/d(per-step reward) [pairs, S]
// (each step's gradient sums over the crops of its pair that cover it). Writes into the given [pairs, S] views.
void qpa_crop_backward(const Eigen::VectorXd& grad_r0, const Eigen::VectorXd& grad_r1,
                       const std::vector<QpaCrop>& crops, int crops_per_pair, double scale,
                       Eigen::Ref<Matrix> grad_first, Eigen::Ref<Matrix> grad_second);

}  // namespace surf::reward
