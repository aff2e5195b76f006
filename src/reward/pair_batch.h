// Internal: a batch of pairs laid out for one forward/backward pass, and the masked segment sums / their
// gradient that connect per-step network outputs to the preference loss.
#pragma once

#include <algorithm>
#include <vector>

#include "surf/reward/pair_store.h"
#include "surf/reward/preference_loss.h"
#include "surf/reward/surf_augment.h"

namespace surf::reward::detail {

// Pairs per forward pass: the next power of two >= n (capped at `cap`), so the nets see few distinct shapes
// (each shape keeps its own workspace); padded rows are zeros and get zero gradient.
inline int padded_pairs(int n, int cap) {
  int p = 1;
  while (p < n) p *= 2;
  return std::max(n, std::min(p, cap));
}

// One forward/backward block: `pairs` real pairs laid out as [first segments | second segments], padded.
struct Block {
  int pairs = 0, padded = 0, length = 0;
  Matrix input, grad;
};

inline void gather(const PairStore& store, const std::vector<int64_t>& perm, int64_t start, int n, int padded, Block& b) {
  const int s = store.length(), d = store.feature_dim();
  b.pairs = n;
  b.padded = padded;
  b.length = s;
  if (b.input.rows() != int64_t(2) * padded * s || b.input.cols() != d) b.input.resize(int64_t(2) * padded * s, d);
  const int64_t seg = int64_t(s) * d;
  // Only the padding needs zeros: every real row is overwritten below.
  std::fill(b.input.data() + n * seg, b.input.data() + padded * seg, 0.0f);
  std::fill(b.input.data() + (int64_t(padded) + n) * seg, b.input.data() + 2 * int64_t(padded) * seg, 0.0f);
  for (int i = 0; i < n; ++i) {
    const int64_t idx = perm[start + i];
    std::copy_n(store.segment(idx, 0), seg, b.input.data() + i * seg);
    std::copy_n(store.segment(idx, 1), seg, b.input.data() + (int64_t(padded) + i) * seg);
  }
}

// Masked segment sums of the net outputs; mask null = all steps.
inline void sums(const Matrix& out, const Block& b, const CropMasks* masks, Eigen::VectorXd& r0, Eigen::VectorXd& r1) {
  r0.setZero(b.pairs);
  r1.setZero(b.pairs);
  for (int i = 0; i < b.pairs; ++i)
    for (int t = 0; t < b.length; ++t) {
      const float m0 = masks ? masks->first(i, t) : 1.0f, m1 = masks ? masks->second(i, t) : 1.0f;
      r0(i) += m0 * out(int64_t(i) * b.length + t, 0);
      r1(i) += m1 * out((int64_t(b.padded) + i) * b.length + t, 0);
    }
}

// Writes dL/d(output) for the block from dL/dR and the masks.
inline void scatter(const PreferenceLoss& loss, double scale, const CropMasks* masks, Block& b) {
  if (b.grad.rows() != b.input.rows()) b.grad.resize(b.input.rows(), 1);
  // Real rows are all written below (masked-out steps get 0); only the padding is zeroed here.
  const int64_t s = b.length;
  std::fill(b.grad.data() + b.pairs * s, b.grad.data() + int64_t(b.padded) * s, 0.0f);
  std::fill(b.grad.data() + (int64_t(b.padded) + b.pairs) * s, b.grad.data() + 2 * int64_t(b.padded) * s, 0.0f);
  for (int i = 0; i < b.pairs; ++i)
    for (int t = 0; t < b.length; ++t) {
      const float m0 = masks ? masks->first(i, t) : 1.0f, m1 = masks ? masks->second(i, t) : 1.0f;
      b.grad(int64_t(i) * b.length + t, 0) = float(scale * loss.grad_first(i) * m0);
      b.grad((int64_t(b.padded) + i) * b.length + t, 0) = float(scale * loss.grad_second(i) * m1);
    }
}

// Copies pairs `keep` (indices into src's real pairs) of block `src` into `dst`, padded to `padded` pairs.
inline void select_pairs(const Block& src, const std::vector<int>& keep, int padded, Block& dst) {
  const int n = static_cast<int>(keep.size());
  const int64_t seg = int64_t(src.length) * src.input.cols();
  dst.pairs = n;
  dst.padded = padded;
  dst.length = src.length;
  if (dst.input.rows() != int64_t(2) * padded * src.length || dst.input.cols() != src.input.cols())
    dst.input.resize(int64_t(2) * padded * src.length, src.input.cols());
  std::fill(dst.input.data() + n * seg, dst.input.data() + padded * seg, 0.0f);
  std::fill(dst.input.data() + (int64_t(padded) + n) * seg, dst.input.data() + 2 * int64_t(padded) * seg, 0.0f);
  for (int k = 0; k < n; ++k) {
    std::copy_n(src.input.data() + int64_t(keep[k]) * seg, seg, dst.input.data() + int64_t(k) * seg);
    std::copy_n(src.input.data() + (int64_t(src.padded) + keep[k]) * seg, seg,
                dst.input.data() + (int64_t(padded) + k) * seg);
  }
}

}  // namespace surf::reward::detail
