// SURF-pixel's member loss (spec/pixels.md §6) on the pixel reward model: the Bradley-Terry loss of labelled
// pairs on their temporal crops, plus lambda times the mean over unlabelled pairs of the confidence-masked loss
// against pseudo-labels. A pseudo-label is the argmax of the softmax of the two central-H sums of r̂ (no
// gradient), kept when its probability is >= tau; the masked pairs still count in the mean. The crops and the
// pseudo-labels are the state SURF pieces of surf_augment.h. Used by the pixel SURF loop (docs/pixels.md).
#pragma once

#include "surf/reward/pixel_reward_model.h"
#include "surf/reward/surf_augment.h"

namespace surf::reward {

// One member's inputs: segments of L = H + 2w steps each, with a crop mask [pairs, L] per segment side (0/1;
// centre_masks for no temporal cropping). `unlabelled` may have 0 pairs (labelled loss only); its labels are
// ignored.
struct PixelSurfBatch {
  PixelSegmentPairs labelled, unlabelled;
  CropMasks labelled_crops, unlabelled_crops;
};

struct PixelSurfLossConfig {
  int label_steps = 50;  // H: the central window the pseudo-labels are judged on
  double tau = 0.99;     // confidence threshold
  double lambda = 0.1;   // weight of the unlabelled term
  void validate() const;
};

struct PixelSurfLossStats {
  double loss = 0.0;             // labelled + lambda * unlabelled
  double labelled_loss = 0.0;    // mean CE over the labelled pairs (crops)
  double unlabelled_loss = 0.0;  // mean over every unlabelled pair of mask * CE (before lambda)
  double accuracy = 0.0;         // share of labelled pairs whose larger cropped sum is the label's
  int confident = 0;             // unlabelled pairs with max probability >= tau
  int unlabelled = 0;            // unlabelled pairs seen
};

// Member m's loss on `batch`, its gradients ACCUMULATED (a forward and a backward per pass of the model's
// pass_pairs pairs, labelled passes first: PixelRewardModel::member_passes). No Adam step. Throws
// std::invalid_argument on inconsistent sizes.
PixelSurfLossStats pixel_surf_member_loss(PixelRewardModel& model, int m, const PixelSurfBatch& batch,
                                          const PixelSurfLossConfig& config);

}  // namespace surf::reward
