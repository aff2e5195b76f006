// Ring buffers of segment pairs (spec §2, §3.2): the labelled store (segments, true rewards, label y in
// {0, 1, -1}) and SURF's unlabelled store, which accumulates pairs from every round and is never cleared.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "surf/reward/segment_pairs.h"
#include "surf/teacher/preference.h"

namespace surf::reward {

class PairStore {
 public:
  // `capacity` pairs (reference: 5e5, never reached); memory grows with the pairs actually stored.
  // `labelled` stores must be given a label per pair; unlabelled stores take none.
  PairStore(int length, int feature_dim, int64_t capacity, bool labelled);

  int length() const { return length_; }
  int feature_dim() const { return feature_dim_; }
  int64_t capacity() const { return capacity_; }
  bool labelled() const { return labelled_; }
  int64_t size() const { return size_; }
  int64_t total_added() const { return total_added_; }  // including overwritten ones

  // Appends pairs; the oldest are overwritten once full. Labels must be 0, 1 or -1 (labelled stores only).
  void add(const SegmentPairs& pairs, const std::vector<int>& labels);
  void add(const SegmentPairs& pairs);  // unlabelled stores only
  // Stores the pairs whose preference is not kSkip with their label value; returns how many were stored.
  int add_labelled(const SegmentPairs& pairs, const std::vector<teacher::Preference>& preferences);

  int label(int64_t i) const;
  // Pointer to pair i's first (which = 0) or second (1) segment: length x feature_dim floats, row-major.
  const float* segment(int64_t i, int which) const;
  const float* true_rewards(int64_t i, int which) const;  // length floats
  // The stored pairs at `indices` as a batch (in that order).
  SegmentPairs get(const std::vector<int64_t>& indices) const;
  std::vector<int> labels(const std::vector<int64_t>& indices) const;
  // k-center features: per pair the flattened STATES only (first obs_dim features of every step) of the first
  // segment then of the second, [size, 2 * length * obs_dim].
  Matrix state_features(int obs_dim) const;

  // Versioned checkpoint (kind "pair_store"); load() checks length, feature_dim and labelled.
  void save(const std::string& path) const;
  void load(const std::string& path);

 private:
  int64_t slot_for_next();
  void check_index(int64_t i) const;

  int length_;
  int feature_dim_;
  int64_t capacity_;
  bool labelled_;
  int64_t size_ = 0;
  int64_t total_added_ = 0;
  std::vector<float> first_, second_;                  // size_ x length x feature_dim
  std::vector<float> rewards_first_, rewards_second_;  // size_ x length
  std::vector<int> labels_;
};

// States-only flattened features of a batch of pairs, as PairStore::state_features.
Matrix state_features(const SegmentPairs& pairs, int obs_dim);

}  // namespace surf::reward
