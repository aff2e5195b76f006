// A batch of segment pairs (sigma^0, sigma^1): per-step obs‖action features and true per-step rewards.
#pragma once

#include <vector>

#include "surf/nn/tensor.h"

namespace surf::reward {

using nn::Matrix;

struct SegmentPairs {
  int length = 0;       // steps per segment (L): 50 PEBBLE, 60 SURF
  int feature_dim = 0;  // obs_dim + action_dim; obs first
  // Features of the first / second segments, [n * length, feature_dim]; row = pair * length + step.
  Matrix first, second;
  // True per-step rewards, [n, length] (for scripted teachers; may be empty columns for a human teacher).
  Matrix reward_first, reward_second;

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
