// QPA's data augmentation (qpa.augmentation; spec beyond-surf §1.3) on the pixel reward model: each labelled pair
// of a minibatch becomes `crops` crops (qpa_crops.h: one length L ~ U{H-15 .. H-5} for both segments, offsets
// inside the labelled window), the returns are sums of the member's per-step r̂ over each crop, and the loss is
// the mean cross-entropy over all crops with the pair's label repeated. The network runs once on every stored
// step; the crops are masks. Pixel PEBBLE / qpa runs use it (docs/pixels.md, "QPA from pixels").
#pragma once

#include <vector>

#include "surf/common/rng.h"
#include "surf/reward/pixel_reward_model.h"
#include "surf/reward/qpa_crops.h"

namespace surf::reward {

// Member m's crop loss on `pairs` (labels 0 / 1) with its parameter gradients ACCUMULATED (no step);
// crops[p * crops_per_pair + c] is crop c of pair p, in steps of the stored segments. accuracy counts crops.
// Throws std::invalid_argument for inconsistent sizes, labels or crops.
PixelRewardStats pixel_qpa_member_loss(PixelRewardModel& model, int m, const PixelSegmentPairs& pairs,
                                       const std::vector<QpaCrop>& crops, int crops_per_pair);

// One training iteration, as PixelRewardModel::train_step with this loss: each member in turn zeroes every
// gradient, draws its own crops from `rng` (sample_qpa_crops), takes the loss and one Adam step. Returns the
// means over members.
PixelRewardStats pixel_qpa_train_step(PixelRewardModel& model, const PixelSegmentPairs& pairs,
                                      const QpaCropConfig& config, Rng& rng);

}  // namespace surf::reward
