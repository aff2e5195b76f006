// Reward-model training rounds: PEBBLE's epochs with early stop (spec §2.1) and SURF's semi-supervised update
// with temporal cropping (spec §2.2, §5.3). Both: per-member shuffles, member losses summed, one Adam step.
#pragma once

#include <cstdint>
#include <functional>

#include "surf/common/rng.h"
#include "surf/reward/pair_store.h"
#include "surf/reward/qpa_crops.h"
#include "surf/reward/reward_ensemble.h"
#include "surf/reward/surf_augment.h"

namespace surf::reward {

struct RewardUpdateStats {
  int epochs = 0;                   // PEBBLE: epochs run
  int64_t steps = 0;                // Adam steps
  double accuracy = 0.0;            // mean over members: PEBBLE last epoch's on-the-fly accuracy; SURF the round's
  double labelled_loss = 0.0;       // mean over steps of the summed-over-members labelled loss / members
  double unlabelled_loss = 0.0;     // SURF: same for the masked pseudo-label loss (before lambda)
  double confident_fraction = 0.0;  // SURF: fraction of unlabelled pairs with max p >= tau
};

// Called after every Adam step of an update with the steps done, the steps planned (PEBBLE: max_epochs x batches;
// its early stop may end sooner) and the running training accuracy. For progress reports only: it sees the
// numbers and changes nothing.
using UpdateProgress = std::function<void(int64_t steps_done, int64_t steps_planned, double accuracy)>;

struct PebbleUpdateConfig {
  int max_epochs = 50;           // the yaml's reward.pebble_epochs (README: 50 DMC, 10 Meta-world; reference cfg 200)
  int batch_size = 128;
  double stop_accuracy = 0.97;   // stop when the mean on-the-fly training accuracy is > this
  double label_margin = 0.0;
  // QPA's augmentation (qpa_crops.h): the labelled loss is the mean over qpa.crops crops per pair; the accuracy
  // then counts crops.
  bool qpa_crops = false;
  QpaCropConfig qpa;
  UpdateProgress progress;  // optional
  void validate() const;
};

// Up to max_epochs passes over all labelled pairs (whole segments summed), minibatches of batch_size (last one
// smaller), a fresh permutation per member per epoch. Requires a non-empty labelled store.
RewardUpdateStats pebble_update(RewardEnsemble& ensemble, const PairStore& labelled, const PebbleUpdateConfig& config,
                                Rng& rng);

struct SurfUpdateConfig {
  int reward_update = 1000;  // iterations = ceil(reward_update * N_labelled / batch_size): the yaml's
                            // reward.surf_update (README Walker 1000; reference cfg 200)
  int64_t iterations = -1;  // > 0 overrides the formula
  int batch_size = 128;     // labelled batch; the unlabelled batch is batch_size * mu
  int mu = 4;               // paper / README (the reference yaml default is 1)
  double lambda = 1.0;
  double tau = 0.99;        // paper / README (the reference yaml default is 0.95)
  bool ssl = true;          // pseudo-labelled unlabelled loss
  bool tda = true;          // temporal crop; off -> both views use the centre window
  CropConfig crop;          // S 60, H 50, c 5
  StateAugmentationConfig augmentation;  // ablations; applied to the strong views (labelled + unlabelled)
  double label_margin = 0.0;
  // QPA's augmentation (qpa_crops.h) of the labelled loss instead of TDA (tda must then be off); the running
  // accuracy then counts crops.
  bool qpa_crops = false;
  QpaCropConfig qpa;
  // > 0: stop after the step at which the round's running training accuracy (all steps so far, all members)
  // is >= this (QPA: 0.98). 0: no early stop (SURF).
  double stop_accuracy = 0.0;
  // Speed only (same mathematics): unlabelled pairs below tau have exactly zero gradient, so when few pairs
  // were confident at a member's previous iteration, pseudo-label with an inference pass and run the
  // training pass on the confident pairs only. Off: one training pass over the whole unlabelled batch.
  bool skip_unconfident_pairs = true;
  // Speed, ours (the yaml's reward.skip_zero_gradient_rows, off by default): each backward pass runs over the
  // rows with a nonzero output gradient only (steps outside the temporal crops, unconfident pairs, padding;
  // Mlp::backward_params_skipping_zero_rows). Same mathematics, but the weight-gradient sums run in another
  // order, so the bits differ from the default's.
  bool skip_zero_gradient_rows = false;
  UpdateProgress progress;  // optional
  void validate() const;
};

int64_t surf_iterations(int reward_update, int64_t num_labelled, int batch_size);

// SURF's update. The stores hold segments of crop.segment_length steps; the unlabelled store may be empty or
// null only when ssl is off. Early stop only with stop_accuracy > 0 (QPA's schedule on this walk).
RewardUpdateStats surf_update(RewardEnsemble& ensemble, const PairStore& labelled, const PairStore* unlabelled,
                              const SurfUpdateConfig& config, Rng& rng);

}  // namespace surf::reward
