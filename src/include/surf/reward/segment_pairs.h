// A batch of segment pairs (sigma^0, sigma^1): per-step obs‖action features and true per-step rewards.
#pragma once

#include <vector>

#include "surf/nn/tensor.h"

namespace surf::reward {

using nn::Matrix;

// Where a pair was cut from: episode index (counted over the store's whole life, i.e. the run's training
// episode when the store saw every episode) and the start step in that episode, of both segments.
struct PairOrigin {
  int64_t episode_first = 0, start_first = 0, episode_second = 0, start_second = 0;
  bool operator==(const PairOrigin& o) const {
    return episode_first == o.episode_first && start_first == o.start_first && episode_second == o.episode_second &&
           start_second == o.start_second;
  }
};

struct SegmentPairs {
  int length = 0;       // steps per segment (L): 50 PEBBLE, 60 SURF
  int feature_dim = 0;  // obs_dim + action_dim; obs first
  // Features of the first / second segments, [n * length, feature_dim]; row = pair * length + step.
  Matrix first, second;
  // True per-step rewards, [n, length] (for scripted teachers; may be empty columns for a human teacher).
  Matrix reward_first, reward_second;
  // One per pair when known (pairs cut by EpisodeStore), else empty; select() and append() keep it.
  std::vector<PairOrigin> origins;

  SegmentPairs() = default;
  SegmentPairs(int n, int length, int feature_dim);

  int size() const { return length > 0 ? static_cast<int>(first.rows() / length) : 0; }
  // Throws std::invalid_argument if shapes disagree or any value is NaN / infinite.
  void validate() const;
  // The pairs at `indices` (in that order; an index out of range throws).
  SegmentPairs select(const std::vector<int>& indices) const;
  // Appends the pairs of `other` (same length and feature_dim).
  void append(const SegmentPairs& other);
};

}  // namespace surf::reward
