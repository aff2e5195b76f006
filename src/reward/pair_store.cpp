#include "surf/reward/pair_store.h"

#include <algorithm>

#include "surf/common/check.h"
#include "surf/nn/serialize.h"

namespace surf::reward {

namespace {
constexpr uint32_t kPairStoreVersion = 1;
}

PairStore::PairStore(int length, int feature_dim, int64_t capacity, bool labelled)
    : length_(length), feature_dim_(feature_dim), capacity_(capacity), labelled_(labelled) {
  require(length > 0 && feature_dim > 0,
          str("pair store: length and feature_dim must be > 0, got ", length, ", ", feature_dim));
  require(capacity > 0, str("pair store: capacity must be > 0, got ", capacity));
}

int64_t PairStore::slot_for_next() {
  const int64_t slot = total_added_ % capacity_;
  if (size_ < capacity_) {
    ++size_;
    const size_t seg = size_t(size_) * length_ * feature_dim_;
    first_.resize(seg);
    second_.resize(seg);
    rewards_first_.resize(size_t(size_) * length_);
    rewards_second_.resize(size_t(size_) * length_);
    labels_.resize(size_);
  }
  ++total_added_;
  return slot;
}

void PairStore::add(const SegmentPairs& pairs, const std::vector<int>& labels) {
  require(labelled_ || labels.empty(), "pair store: an unlabelled store takes no labels");
  require(pairs.length == length_ && pairs.feature_dim == feature_dim_,
          str("pair store: pairs of length ", pairs.length, " / dim ", pairs.feature_dim, ", store holds ", length_,
              " / ", feature_dim_));
  pairs.validate();
  const int n = pairs.size();
  if (labelled_) {
    require(static_cast<int>(labels.size()) == n,
            str("pair store: ", labels.size(), " labels for ", n, " pairs"));
    for (int y : labels) require(y == 0 || y == 1 || y == -1, str("pair store: label must be 0, 1 or -1, got ", y));
  }
  const int64_t seg = int64_t(length_) * feature_dim_;
  for (int i = 0; i < n; ++i) {
    const int64_t slot = slot_for_next();
    std::copy_n(pairs.first.data() + i * seg, seg, first_.data() + slot * seg);
    std::copy_n(pairs.second.data() + i * seg, seg, second_.data() + slot * seg);
    std::copy_n(pairs.reward_first.row(i).data(), length_, rewards_first_.data() + slot * length_);
    std::copy_n(pairs.reward_second.row(i).data(), length_, rewards_second_.data() + slot * length_);
    labels_[slot] = labelled_ ? labels[i] : 0;
  }
}

void PairStore::add(const SegmentPairs& pairs) {
  require(!labelled_, "pair store: a labelled store needs a label per pair");
  add(pairs, {});
}

int PairStore::add_labelled(const SegmentPairs& pairs, const std::vector<teacher::Preference>& preferences) {
  require(static_cast<int>(preferences.size()) == pairs.size(),
          str("pair store: ", preferences.size(), " preferences for ", pairs.size(), " pairs"));
  std::vector<int> keep, labels;
  for (size_t i = 0; i < preferences.size(); ++i) {
    if (preferences[i] == teacher::Preference::kSkip) continue;
    keep.push_back(static_cast<int>(i));
    labels.push_back(teacher::label_value(preferences[i]));
  }
  if (!keep.empty()) add(pairs.select(keep), labels);
  return static_cast<int>(keep.size());
}

void PairStore::check_index(int64_t i) const {
  require(i >= 0 && i < size_, str("pair store: index ", i, " out of range [0, ", size_, ")"));
}

int PairStore::label(int64_t i) const {
  check_index(i);
  require(labelled_, "pair store: an unlabelled store has no labels");
  return labels_[i];
}

const float* PairStore::segment(int64_t i, int which) const {
  check_index(i);
  require(which == 0 || which == 1, "pair store: segment index must be 0 or 1");
  return (which == 0 ? first_ : second_).data() + i * length_ * feature_dim_;
}

const float* PairStore::true_rewards(int64_t i, int which) const {
  check_index(i);
  require(which == 0 || which == 1, "pair store: segment index must be 0 or 1");
  return (which == 0 ? rewards_first_ : rewards_second_).data() + i * length_;
}

SegmentPairs PairStore::get(const std::vector<int64_t>& indices) const {
  SegmentPairs out(static_cast<int>(indices.size()), length_, feature_dim_);
  const int64_t seg = int64_t(length_) * feature_dim_;
  for (size_t k = 0; k < indices.size(); ++k) {
    std::copy_n(segment(indices[k], 0), seg, out.first.data() + k * seg);
    std::copy_n(segment(indices[k], 1), seg, out.second.data() + k * seg);
    std::copy_n(true_rewards(indices[k], 0), length_, out.reward_first.row(k).data());
    std::copy_n(true_rewards(indices[k], 1), length_, out.reward_second.row(k).data());
  }
  return out;
}

std::vector<int> PairStore::labels(const std::vector<int64_t>& indices) const {
  std::vector<int> out;
  out.reserve(indices.size());
  for (int64_t i : indices) out.push_back(label(i));
  return out;
}

namespace {
void flatten_states(const float* segment, int length, int feature_dim, int obs_dim, float* dest) {
  for (int t = 0; t < length; ++t) std::copy_n(segment + int64_t(t) * feature_dim, obs_dim, dest + int64_t(t) * obs_dim);
}
}  // namespace

Matrix PairStore::state_features(int obs_dim) const {
  require(obs_dim > 0 && obs_dim <= feature_dim_, str("pair store: obs_dim ", obs_dim, " not in [1, ", feature_dim_, "]"));
  const int64_t half = int64_t(length_) * obs_dim;
  Matrix out(size_, 2 * half);
  for (int64_t i = 0; i < size_; ++i) {
    flatten_states(segment(i, 0), length_, feature_dim_, obs_dim, out.row(i).data());
    flatten_states(segment(i, 1), length_, feature_dim_, obs_dim, out.row(i).data() + half);
  }
  return out;
}

Matrix state_features(const SegmentPairs& pairs, int obs_dim) {
  require(obs_dim > 0 && obs_dim <= pairs.feature_dim,
          str("state features: obs_dim ", obs_dim, " not in [1, ", pairs.feature_dim, "]"));
  const int n = pairs.size();
  const int64_t half = int64_t(pairs.length) * obs_dim;
  const int64_t seg = int64_t(pairs.length) * pairs.feature_dim;
  Matrix out(n, 2 * half);
  for (int i = 0; i < n; ++i) {
    flatten_states(pairs.first.data() + i * seg, pairs.length, pairs.feature_dim, obs_dim, out.row(i).data());
    flatten_states(pairs.second.data() + i * seg, pairs.length, pairs.feature_dim, obs_dim,
                   out.row(i).data() + half);
  }
  return out;
}

void PairStore::save(const std::string& path) const {
  nn::BinaryWriter out;
  out.i64("length", length_);
  out.i64("feature_dim", feature_dim_);
  out.i64("capacity", capacity_);
  out.u32("labelled", labelled_ ? 1 : 0);
  out.i64("size", size_);
  out.i64("total_added", total_added_);
  out.floats("first", first_.data(), first_.size());
  out.floats("second", second_.data(), second_.size());
  out.floats("rewards_first", rewards_first_.data(), rewards_first_.size());
  out.floats("rewards_second", rewards_second_.data(), rewards_second_.size());
  std::vector<float> labels(labels_.begin(), labels_.end());
  out.floats("labels", labels.data(), labels.size());
  out.save(path, "pair_store", kPairStoreVersion);
}

void PairStore::load(const std::string& path) {
  nn::BinaryReader in(path, "pair_store", kPairStoreVersion);
  const int64_t length = in.i64("length"), feature_dim = in.i64("feature_dim");
  const int64_t capacity = in.i64("capacity");
  const bool labelled = in.u32("labelled") != 0;
  require(length == length_ && feature_dim == feature_dim_ && labelled == labelled_,
          str("pair store file ", path, " holds ", labelled ? "labelled" : "unlabelled", " pairs of length ", length,
              " / dim ", feature_dim, "; this store: ", labelled_ ? "labelled" : "unlabelled", ", ", length_, " / ",
              feature_dim_));
  const int64_t size = in.i64("size"), total = in.i64("total_added");
  require(size >= 0 && size <= capacity && total >= size,
          str("pair store file ", path, ": inconsistent size ", size, " / capacity ", capacity));
  require(size <= capacity_ && capacity == capacity_,
          str("pair store file ", path, " has capacity ", capacity, ", this store ", capacity_));
  const uint64_t seg = uint64_t(size) * length_ * feature_dim_;
  std::vector<float> first(seg), second(seg), r0(size * length_), r1(size * length_), labels(size);
  in.floats("first", first.data(), seg);
  in.floats("second", second.data(), seg);
  in.floats("rewards_first", r0.data(), r0.size());
  in.floats("rewards_second", r1.data(), r1.size());
  in.floats("labels", labels.data(), labels.size());
  in.expect_end();
  std::vector<int> int_labels(size);
  for (int64_t i = 0; i < size; ++i) {
    int_labels[i] = static_cast<int>(labels[i]);
    require(!labelled_ || int_labels[i] == 0 || int_labels[i] == 1 || int_labels[i] == -1,
            str("pair store file ", path, ": bad label ", labels[i], " at ", i));
  }
  size_ = size;
  total_added_ = total;
  first_.swap(first);
  second_.swap(second);
  rewards_first_.swap(r0);
  rewards_second_.swap(r1);
  labels_.swap(int_labels);
}

}  // namespace surf::reward
