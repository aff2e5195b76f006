// SURF-pixel's reward training on the frame replay (spec/pixels.md §6; S pixel_train_PEBBLE_semi.py
// semi_train_reward): labelled pairs and the unlabelled pool, both kept as (episode id, start) indices of
// L = H + 2w stored steps; every iteration takes each member in turn (zero every gradient, that member's SURF
// loss on its own minibatch and fresh crops, one Adam step). Used by pixel SURF runs (docs/pixels.md).
#pragma once

#include <cstdint>
#include <vector>

#include "surf/common/rng.h"
#include "surf/loop/pixel_preferences.h"
#include "surf/reward/pixel_surf_loss.h"

namespace surf {

struct PixelSurfSpec {
  int reward_update = 20;     // iterations = reward_update * ceil(min(N_labelled, capacity) / batch)
  int batch = 16;             // labelled pairs per member step; the unlabelled batch is unlabelled_batch
  int unlabelled_batch = 16;  // mu * batch (mu = 1)
  int crop = 2;               // c: crop lengths U{H - c .. H + c}, shared by the two segments of a pair
  double tau = 0.99, lambda = 0.1;
  bool ssl = true;            // the unlabelled term
  bool tda = true;            // temporal crops; off: every view is the central H
  void validate(const PixelQuerySpec& query) const;  // throws std::invalid_argument naming the bad field
};

// reward_update * ceil(labelled / batch) (S: reward_update passes of the labelled buffer in minibatches).
int64_t pixel_surf_iterations(int reward_update, int64_t labelled, int batch);

struct PixelSurfStats {
  int64_t iterations = 0;        // each is one Adam step per member
  double accuracy = 0.0;         // mean over iterations and members of the labelled crop accuracy
  double labelled_loss = 0.0;    // their mean labelled loss
  double unlabelled_loss = 0.0;  // their mean masked unlabelled loss (before lambda)
  int64_t confident = 0;         // unlabelled pairs at or above tau, summed over iterations and members
  int64_t unlabelled_seen = 0;   // unlabelled pairs seen, likewise
};

// Trains `model` for pixel_surf_iterations(...) iterations. Each member has its own permutations of the labelled
// pairs and of the unlabelled pool, reshuffled (every member) when a pass over that set ends; the last batch of
// a pass is smaller. Crops are drawn per member and iteration in the order: labelled pairs, then unlabelled.
// `unlabelled` may be empty only with spec.ssl off. query.shift is w.
PixelSurfStats train_surf_pixel(reward::PixelRewardModel& model, const rl::FrameReplay& replay,
                                const PixelQuerySpec& query, const std::vector<PixelPair>& labelled,
                                const std::vector<PixelPair>& unlabelled, const PixelSurfSpec& spec, Rng& rng);

}  // namespace surf
