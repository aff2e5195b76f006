// SURF temporal crop masks, pseudo-labels and state augmentations.
#include "surf/reward/surf_augment.h"

#include <cmath>

#include <gtest/gtest.h>

namespace surf::reward {
namespace {

TEST(CropMasks, LengthsOffsetsAndSharing) {
  CropConfig config;  // S 60, H 50, c 5
  Rng rng(21);
  const int n = 20000;
  CropMasks m = sample_crop_masks(n, config, rng);
  ASSERT_EQ(m.first.rows(), n);
  ASSERT_EQ(m.first.cols(), 60);
  std::vector<int> length_count(61, 0), start_count(61, 0);
  int different_offsets = 0;
  for (int i = 0; i < n; ++i) {
    const int len0 = int(m.first.row(i).sum()), len1 = int(m.second.row(i).sum());
    ASSERT_EQ(len0, len1);  // same H' for both segments
    ASSERT_GE(len0, 45);
    ASSERT_LE(len0, 55);
    ++length_count[len0];
    int k[2];
    for (int w = 0; w < 2; ++w) {
      const Matrix& mask = w ? m.second : m.first;
      int first_one = 0;
      while (mask(i, first_one) == 0) ++first_one;
      k[w] = first_one;
      // Contiguous: exactly H' ones starting at k.
      ASSERT_EQ(mask.row(i).segment(first_one, len0).sum(), len0);
      ASSERT_LE(first_one + len0, 60);
      for (int t = 0; t < 60; ++t) ASSERT_TRUE(mask(i, t) == 0.0f || mask(i, t) == 1.0f);
    }
    if (len0 == 45) ++start_count[k[0]];
    different_offsets += k[0] != k[1];
  }
  for (int len = 45; len <= 55; ++len) EXPECT_NEAR(length_count[len] / double(n), 1.0 / 11, 0.01) << len;
  // For H' = 45, offsets cover {0 .. 15}, both ends included.
  EXPECT_GT(start_count[0], 0);
  EXPECT_GT(start_count[15], 0);
  EXPECT_GT(different_offsets, n / 2);  // independent offsets
}

TEST(CropMasks, CentreMaskAndConfigErrors) {
  CropMasks c = centre_masks(2, CropConfig{});
  EXPECT_EQ(c.first.row(1).sum(), 50);
  EXPECT_EQ(c.first(0, 4), 0);
  EXPECT_EQ(c.first(0, 5), 1);
  EXPECT_EQ(c.second(0, 54), 1);
  EXPECT_EQ(c.second(0, 55), 0);
  Rng rng(1);
  EXPECT_THROW(sample_crop_masks(3, CropConfig{60, 50, 20}, rng), std::invalid_argument);
  EXPECT_THROW(sample_crop_masks(3, CropConfig{59, 50, 1}, rng), std::invalid_argument);
}

TEST(PseudoLabels, ArgmaxAndConfidenceThreshold) {
  const double margin = std::log(0.99 / 0.01);  // |dR| where max p == 0.99
  Eigen::VectorXd r0(5), r1(5);
  r0 << 0, 10, 0, 0, 3;
  r1 << 10, 0, margin + 1e-9, margin - 1e-6, 3;
  PseudoLabels p = pseudo_labels(r0, r1, 0.99);
  EXPECT_EQ(p.labels, (std::vector<int>{1, 0, 1, 1, 0}));  // tie -> 0
  EXPECT_EQ(p.confident(0), 1);
  EXPECT_EQ(p.confident(1), 1);
  EXPECT_EQ(p.confident(2), 1);  // at (just above) the threshold: >= tau
  EXPECT_EQ(p.confident(3), 0);
  EXPECT_EQ(p.confident(4), 0);
  EXPECT_EQ(p.num_confident, 3);
  EXPECT_THROW(pseudo_labels(r0, Eigen::VectorXd(4), 0.99), std::invalid_argument);
  EXPECT_THROW(pseudo_labels(r0, r1, 0.3), std::invalid_argument);
}

TEST(StateAugmentation, ScalesOrPerturbsStatesOnly) {
  Matrix f = Matrix::Ones(6, 3);  // 2 segments of 3 steps, obs_dim 2, 1 action column
  Rng rng(2);
  StateAugmentationConfig ras;
  ras.kind = StateAugmentation::kRandomAmplitudeScaling;
  Matrix a = f;
  augment_states(a, 3, 2, ras, rng);
  for (int s = 0; s < 2; ++s) {
    const float z = a(3 * s, 0);
    EXPECT_GE(z, 0.8f);
    EXPECT_LE(z, 1.2f);
    EXPECT_TRUE((a.block(3 * s, 0, 3, 2).array() == z).all());  // one factor per segment
  }
  EXPECT_NE(a(0, 0), a(3, 0));
  EXPECT_TRUE((a.col(2).array() == 1).all());  // actions untouched
  StateAugmentationConfig gn;
  gn.kind = StateAugmentation::kGaussianNoise;
  gn.noise_stddev = 0.1f;
  Matrix big = Matrix::Zero(3000, 3);
  augment_states(big, 3, 2, gn, rng);
  const double sd = std::sqrt(big.leftCols(2).array().square().mean());
  EXPECT_NEAR(sd, 0.1, 0.005);
  EXPECT_TRUE((big.col(2).array() == 0).all());
  Matrix none = f;
  augment_states(none, 3, 2, StateAugmentationConfig{}, rng);
  EXPECT_EQ(none, f);
  EXPECT_THROW(augment_states(f, 4, 2, ras, rng), std::invalid_argument);
}

}  // namespace
}  // namespace surf::reward
