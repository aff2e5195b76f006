// SURF-pixel's and PEBBLE-pixel's queries on the frame replay (spec/pixels.md §6), for the pixel reward model:
// segment pairs drawn uniformly from the latest complete episodes, kept as (episode id, start) indices rather
// than pixels, labelled by the perfect scripted teacher on the central steps, assembled into the model's
// PixelSegmentPairs, and PEBBLE-pixel's training passes; used by pixel PEBBLE runs (docs/pixels.md).
#pragma once

#include <cstdint>
#include <vector>

#include "surf/common/rng.h"
#include "surf/reward/pixel_reward_model.h"
#include "surf/reward/qpa_crops.h"
#include "surf/rl/frame_replay.h"

namespace surf {

struct PixelQuerySpec {
  int label_steps = 50;      // H, the steps the teacher sums (segment)
  int shift = 0;             // w: stored segments are H + 2w steps (SURF-pixel: 2 walker / quadruped, 5 cheetah)
  int recent_episodes = 20;  // reward_max_episodes: pairs come from the latest complete episodes
  int stored_steps() const { return label_steps + 2 * shift; }
};

// One segment: the replay episode (its id, which survives eviction) and the entry t of its first action.
struct PixelSegment {
  uint64_t episode_id = 0;
  int start = 0;
};

struct PixelPair {
  PixelSegment first, second;
  int label = -1;  // 1: the second segment's central H true rewards sum higher; 0 otherwise (ties go to the first)
};

// `n` pairs: each segment from an episode drawn uniformly with replacement among the latest `recent_episodes`
// complete ones, start t ~ U{1 .. T - (L + 2) + 1} (S: room for the 2 earlier stack frames). Unlabelled. Throws
// std::logic_error when no complete episode is long enough.
std::vector<PixelPair> sample_pixel_pairs(const rl::FrameReplay& replay, int n, const PixelQuerySpec& spec,
                                          Rng& rng);
// The perfect teacher: labels every pair from the replay's true rewards over steps start + w .. start + w + H - 1.
void label_pixel_pairs(const rl::FrameReplay& replay, const PixelQuerySpec& spec, std::vector<PixelPair>& pairs);
// The model's input for `pairs` (all L stored steps each): step i of a segment is (the stack before action
// start + i, that action). Throws std::runtime_error when an episode has been evicted.
void gather_pixel_pairs(const rl::FrameReplay& replay, const PixelQuerySpec& spec,
                        const std::vector<PixelPair>& pairs, reward::PixelSegmentPairs& out);

struct PebblePixelStats {
  int passes = 0;          // passes over the labelled pairs
  double accuracy = 0.0;   // mean training accuracy of the last pass
  double loss = 0.0;       // its mean loss
};
// PEBBLE-pixel (S pixel_train_PEBBLE.py): up to `max_passes` shuffled passes over `labelled` in minibatches of
// `batch` (a train_step each), stopping after the first pass whose mean accuracy exceeds `stop_accuracy` (0.97).
// Requires spec.shift = 0 (PEBBLE-pixel's time_shift): the loss sums every stored step, the labels the central H.
// With `crops` (qpa.augmentation; pixel_qpa_loss.h) each step takes QPA's crop loss instead, drawing its crops
// from `rng` after the pass's shuffle, and the accuracy counts crops.
PebblePixelStats train_pebble_pixel(reward::PixelRewardModel& model, const rl::FrameReplay& replay,
                                    const PixelQuerySpec& spec, const std::vector<PixelPair>& labelled,
                                    int max_passes, int batch, double stop_accuracy, Rng& rng,
                                    const reward::QpaCropConfig* crops = nullptr);

// The replay's model rewards from the ensemble mean (FrameReplay::relabel).
void relabel_with_pixel_model(reward::PixelRewardModel& model, rl::FrameReplay& replay, int chunk = 64);

}  // namespace surf
