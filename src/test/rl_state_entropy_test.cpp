// PEBBLE's k-NN state-entropy reward: distances against brute force, the running-std update (reference bug
// and corrected), and the speed of the paper-sized call.
// GCC 12 reports a false -Wmaybe-uninitialized inside Eigen's AVX-512 reductions used by the checks below.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include "surf/rl/state_entropy.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "surf/common/rng.h"

namespace surf::rl {
namespace {

nn::Matrix random_matrix(int64_t rows, int64_t cols, Rng& rng, double scale, double offset) {
  nn::Matrix m(rows, cols);
  for (int64_t i = 0; i < m.size(); ++i) m.data()[i] = float(offset + scale * rng.normal());
  return m;
}

std::vector<double> brute_force(const nn::Matrix& batch, const nn::Matrix& buffer, int k) {
  std::vector<double> out;
  for (int64_t i = 0; i < batch.rows(); ++i) {
    std::vector<double> d;
    for (int64_t j = 0; j < buffer.rows(); ++j)
      d.push_back((batch.row(i).cast<double>() - buffer.row(j).cast<double>()).norm());
    std::nth_element(d.begin(), d.begin() + k, d.end());
    out.push_back(d[k]);
  }
  return out;
}

TEST(KnnDistance, MatchesBruteForceIncludingSelfAndLargeOffsets) {
  Rng rng(3);
  // Buffer of 3000 states with a large common offset (fp32 cancellation would show), batch = 64 of its rows
  // (so self is at distance 0) plus 16 fresh states. Chunk 512: several chunks and a padded last one.
  nn::Matrix buffer = random_matrix(3000, 24, rng, 1.0, 50.0);
  nn::Matrix batch(80, 24);
  for (int i = 0; i < 64; ++i) batch.row(i) = buffer.row(i * 37);
  batch.bottomRows(16) = random_matrix(16, 24, rng, 1.0, 50.0);
  KnnDistance knn;
  const Eigen::VectorXf got = knn.compute(batch, buffer.data(), buffer.rows(), 5, 512);
  const std::vector<double> want = brute_force(batch, buffer, 5);
  for (int i = 0; i < 80; ++i) EXPECT_NEAR(got(i), want[i], 1e-4 * want[i]) << i;
  // k = 0 with self in the buffer: distance 0.
  const Eigen::VectorXf zero = knn.compute(batch.topRows(64), buffer.data(), buffer.rows(), 0, 512);
  EXPECT_NEAR(zero.cwiseAbs().maxCoeff(), 0.0f, 1e-6f);
  // Duplicates: a buffer of identical rows gives 0 for a batch row equal to them.
  nn::Matrix same = nn::Matrix::Ones(10, 3);
  EXPECT_EQ(knn.compute(same.topRows(2), same.data(), 10, 5, 4)(0), 0.0f);
}

TEST(KnnDistance, BadInput) {
  KnnDistance knn;
  nn::Matrix buffer = nn::Matrix::Zero(5, 3), batch = nn::Matrix::Zero(2, 3);
  EXPECT_THROW(knn.compute(batch, buffer.data(), 5, 5), std::invalid_argument);  // needs k + 1 = 6 rows
  batch(0, 0) = NAN;
  EXPECT_THROW(knn.compute(batch, buffer.data(), 5, 2), std::invalid_argument);
}

TEST(RunningMeanStd, ReferenceBugAndCorrectedUpdate) {
  Eigen::VectorXf x(4);
  x << 1, 2, 3, 6;  // mean 3, unbiased var 14/3
  for (auto mode : {RunningMeanUpdate::kReference, RunningMeanUpdate::kCorrected}) {
    RunningMeanStd s(mode);
    s.update(x);
    const double n0 = 1e-4, total = n0 + 4, delta = 3.0;
    const double mean = mode == RunningMeanUpdate::kReference ? 0 + delta + 4 / total : delta * 4 / total;
    const double var = (1.0 * n0 + 14.0 / 3 * 4 + delta * delta * n0 * 4 / total) / total;
    EXPECT_NEAR(s.mean(), mean, 1e-12);
    EXPECT_NEAR(s.var(), var, 1e-12);
    EXPECT_NEAR(s.count(), total, 1e-12);
    // Second batch: the delta uses the (buggy) stored mean.
    Eigen::VectorXf y(2);
    y << 10, 12;  // mean 11, var 2
    s.update(y);
    const double delta2 = 11 - mean, total2 = total + 2;
    const double mean2 = mode == RunningMeanUpdate::kReference ? mean + delta2 + 2 / total2 : mean + delta2 * 2 / total2;
    const double var2 = (var * total + 2.0 * 2 + delta2 * delta2 * total * 2 / total2) / total2;
    EXPECT_NEAR(s.mean(), mean2, 1e-9);
    EXPECT_NEAR(s.var(), var2, 1e-9);
    EXPECT_NEAR(s.std(), std::sqrt(var2), 1e-9);
  }
  RunningMeanStd s;
  EXPECT_THROW(s.update(Eigen::VectorXf::Ones(1)), std::invalid_argument);
}

TEST(StateEntropyReward, NormalisesByRunningStdAfterUpdating) {
  Rng rng(5);
  nn::Matrix buffer = random_matrix(500, 6, rng, 1.0, 0.0);
  nn::Matrix batch = buffer.topRows(32);
  StateEntropyReward reward;
  nn::Matrix r;
  reward.compute(batch, buffer.data(), buffer.rows(), r);
  ASSERT_EQ(r.rows(), 32);
  ASSERT_EQ(r.cols(), 1);
  KnnDistance knn;
  const Eigen::VectorXf d = knn.compute(batch, buffer.data(), buffer.rows(), 5);
  RunningMeanStd expected;
  expected.update(d);
  for (int i = 0; i < 32; ++i) EXPECT_NEAR(r(i, 0), d(i) / expected.std(), 1e-5);
  EXPECT_NEAR(reward.stats().var(), expected.var(), 1e-9);
  // The Eigen-view overload agrees (and keeps updating the same stats).
  nn::Matrix r2;
  reward.compute(batch, Eigen::Map<const nn::Matrix>(buffer.data(), 500, 6), r2);
  expected.update(d);
  EXPECT_NEAR(r2(3, 0), d(3) / expected.std(), 1e-5);
}

TEST(StateEntropyReward, PaperSizedCallIsFast) {
  Rng rng(9);
  nn::Matrix buffer = random_matrix(10000, 24, rng, 1.0, 0.0);
  nn::Matrix batch = random_matrix(1024, 24, rng, 1.0, 0.0);
  StateEntropyReward reward;
  nn::Matrix r;
  reward.compute(batch, buffer.data(), buffer.rows(), r);  // warm-up (primitive creation)
  const int repeats = 5;
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < repeats; ++i) reward.compute(batch, buffer.data(), buffer.rows(), r);
  const double ms = 1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / repeats;
  std::printf("state entropy: batch 1024 x buffer 10000 x dim 24: %.1f ms per call\n", ms);
  EXPECT_LT(ms, 500.0);  // generous bound for a loaded shared machine
  EXPECT_TRUE(r.allFinite());
}

}  // namespace
}  // namespace surf::rl
