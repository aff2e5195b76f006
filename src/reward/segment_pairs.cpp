#include "surf/reward/segment_pairs.h"

#include "surf/common/check.h"
#include "surf/nn/loss.h"

namespace surf::reward {

SegmentPairs::SegmentPairs(int n, int length_, int feature_dim_) : length(length_), feature_dim(feature_dim_) {
  require(n >= 0 && length_ > 0 && feature_dim_ > 0,
          str("segment pairs: bad shape n=", n, " length=", length_, " feature_dim=", feature_dim_));
  first = Matrix::Zero(int64_t(n) * length, feature_dim);
  second = Matrix::Zero(int64_t(n) * length, feature_dim);
  reward_first = Matrix::Zero(n, length);
  reward_second = Matrix::Zero(n, length);
}

void SegmentPairs::validate() const {
  require(length > 0 && feature_dim > 0, str("segment pairs: length ", length, " / feature_dim ", feature_dim));
  require(first.rows() % length == 0, str("segment pairs: ", first.rows(), " rows is not a multiple of ", length));
  const int64_t n = first.rows() / length;
  require(first.cols() == feature_dim && second.cols() == feature_dim && second.rows() == first.rows(),
          str("segment pairs: feature matrices must both be [", first.rows(), " x ", feature_dim, "], got [",
              first.rows(), " x ", first.cols(), "] and [", second.rows(), " x ", second.cols(), "]"));
  require(reward_first.rows() == n && reward_second.rows() == n && reward_first.cols() == length &&
              reward_second.cols() == length,
          str("segment pairs: reward matrices must be [", n, " x ", length, "]"));
  require(origins.empty() || int64_t(origins.size()) == n,
          str("segment pairs: ", origins.size(), " origins for ", n, " pairs"));
  nn::require_finite(first, "segment pairs: first-segment features");
  nn::require_finite(second, "segment pairs: second-segment features");
  nn::require_finite(reward_first, "segment pairs: first-segment rewards");
  nn::require_finite(reward_second, "segment pairs: second-segment rewards");
}

SegmentPairs SegmentPairs::select(const std::vector<int>& indices) const {
  const int n = size();
  SegmentPairs out(static_cast<int>(indices.size()), length, feature_dim);
  for (size_t k = 0; k < indices.size(); ++k) {
    const int i = indices[k];
    require(i >= 0 && i < n, str("segment pairs: index ", i, " out of range [0, ", n, ")"));
    out.first.middleRows(int64_t(k) * length, length) = first.middleRows(int64_t(i) * length, length);
    out.second.middleRows(int64_t(k) * length, length) = second.middleRows(int64_t(i) * length, length);
    out.reward_first.row(k) = reward_first.row(i);
    out.reward_second.row(k) = reward_second.row(i);
    if (!origins.empty()) out.origins.push_back(origins.at(i));
  }
  return out;
}

void SegmentPairs::append(const SegmentPairs& other) {
  if (size() == 0 && length == 0) {
    *this = other;
    return;
  }
  require(other.length == length && other.feature_dim == feature_dim,
          str("segment pairs: cannot append length ", other.length, " / dim ", other.feature_dim, " to length ",
              length, " / dim ", feature_dim));
  // Origins survive only when both sides know theirs.
  const bool keep_origins = origins.size() == size_t(size()) && other.origins.size() == size_t(other.size());
  auto stack = [](Matrix& a, const Matrix& b) {
    Matrix joined(a.rows() + b.rows(), b.cols());
    joined.topRows(a.rows()) = a;
    joined.bottomRows(b.rows()) = b;
    a.swap(joined);
  };
  stack(first, other.first);
  stack(second, other.second);
  stack(reward_first, other.reward_first);
  stack(reward_second, other.reward_second);
  if (keep_origins) {
    origins.insert(origins.end(), other.origins.begin(), other.origins.end());
  } else {
    origins.clear();
  }
}

}  // namespace surf::reward
