// QPA's augmentation of the labelled loss: crop lengths, offsets and masks, crop returns and loss against a
// direct computation, the backward pass against finite differences, and QPA's schedule (step count, early stop)
// on the iteration walk.
#include "surf/reward/qpa_crops.h"

#include <cmath>
#include <set>

#include <gtest/gtest.h>

#include "surf/reward/preference_loss.h"
#include "surf/reward/reward_update.h"

namespace surf::reward {
namespace {

TEST(QpaCrops, LengthsOffsetsSharingAndWindow) {
  QpaCropConfig config;  // S = H = 50, 20 crops
  Rng rng(5);
  const int pairs = 500;
  const auto crops = sample_qpa_crops(pairs, config, rng);
  ASSERT_EQ(crops.size(), size_t(pairs) * 20);
  std::set<int> lengths, starts_at_35;
  int different = 0;
  for (const QpaCrop& c : crops) {
    ASSERT_GE(c.length, 35);
    ASSERT_LE(c.length, 45);
    ASSERT_GE(c.start_first, 0);
    ASSERT_GE(c.start_second, 0);
    ASSERT_LE(c.start_first + c.length, 50);
    ASSERT_LE(c.start_second + c.length, 50);
    lengths.insert(c.length);
    if (c.length == 35) starts_at_35.insert(c.start_first);
    different += c.start_first != c.start_second;
  }
  EXPECT_EQ(lengths.size(), 11u);       // U{H-15 .. H-5}, both ends
  EXPECT_EQ(starts_at_35.size(), 16u);  // k in {0 .. H - L} = {0 .. 15}
  EXPECT_GT(different, int(crops.size()) / 2);  // independent offsets

  // SURF's 60-step segments: crops stay inside the labelled window [5, 55).
  QpaCropConfig surf{60, 5, 50, 20};
  for (const QpaCrop& c : sample_qpa_crops(200, surf, rng)) {
    ASSERT_GE(std::min(c.start_first, c.start_second), 5);
    ASSERT_LE(std::max(c.start_first, c.start_second) + c.length, 55);
  }
  EXPECT_THROW(sample_qpa_crops(1, QpaCropConfig{50, 0, 15, 20}, rng), std::invalid_argument);
  EXPECT_THROW(sample_qpa_crops(1, QpaCropConfig{50, 5, 50, 20}, rng), std::invalid_argument);
}

// Per-step rewards of `pairs` pairs of `s` steps, deterministic.
Matrix step_rewards(int pairs, int s, int salt) {
  Matrix m(pairs, s);
  for (int i = 0; i < pairs; ++i)
    for (int t = 0; t < s; ++t) m(i, t) = std::sin(0.37f * float(t + 1) + 1.3f * float(i) + float(salt));
  return m;
}

TEST(QpaCrops, ReturnsAndLossEqualTheMaskedDirectComputation) {
  const QpaCropConfig config;
  const int pairs = 3, s = 50;
  Rng rng(9);
  const auto crops = sample_qpa_crops(pairs, config, rng);
  const Matrix a = step_rewards(pairs, s, 0), b = step_rewards(pairs, s, 7);
  Eigen::VectorXd r0, r1;
  qpa_crop_returns(a, b, crops, config.crops, r0, r1);
  const std::vector<int> labels = {1, 0, 1};
  double direct_loss = 0.0;
  for (size_t j = 0; j < crops.size(); ++j) {
    const int pair = int(j) / config.crops;
    // The 0/1 mask over all 50 steps, as the reference applies it.
    double m0 = 0.0, m1 = 0.0;
    for (int t = 0; t < s; ++t) {
      const bool in0 = t >= crops[j].start_first && t < crops[j].start_first + crops[j].length;
      const bool in1 = t >= crops[j].start_second && t < crops[j].start_second + crops[j].length;
      m0 += in0 ? a(pair, t) : 0.0;
      m1 += in1 ? b(pair, t) : 0.0;
    }
    EXPECT_NEAR(r0(j), m0, 1e-5);
    EXPECT_NEAR(r1(j), m1, 1e-5);
    const double p1 = 1.0 / (1.0 + std::exp(m0 - m1));
    direct_loss -= std::log(labels[pair] == 1 ? p1 : 1.0 - p1);
  }
  direct_loss /= double(crops.size());  // mean over the 20 * b crops
  std::vector<int> repeated(crops.size());
  for (size_t j = 0; j < crops.size(); ++j) repeated[j] = labels[j / config.crops];
  EXPECT_NEAR(preference_loss(r0, r1, repeated).loss, direct_loss, 1e-9);
}

TEST(QpaCrops, BackwardMatchesFiniteDifferences) {
  const QpaCropConfig config{60, 5, 50, 4};
  const int pairs = 2, s = 60;
  Rng rng(3);
  const auto crops = sample_qpa_crops(pairs, config, rng);
  const std::vector<int> labels = {0, 1};
  std::vector<int> repeated(crops.size());
  for (size_t j = 0; j < crops.size(); ++j) repeated[j] = labels[j / config.crops];
  const Matrix a = step_rewards(pairs, s, 1), b = step_rewards(pairs, s, 4);
  auto loss_of = [&](const Matrix& x, const Matrix& y) {
    Eigen::VectorXd r0, r1;
    qpa_crop_returns(x, y, crops, config.crops, r0, r1);
    return preference_loss(r0, r1, repeated);
  };
  const PreferenceLoss loss = loss_of(a, b);
  Matrix g0(pairs, s), g1(pairs, s);
  qpa_crop_backward(loss.grad_first, loss.grad_second, crops, config.crops, 1.0, g0, g1);
  const float eps = 1e-2f;
  int uncovered = 0;
  for (int i = 0; i < pairs; ++i)
    for (int t = 0; t < s; ++t)
      for (int which = 0; which < 2; ++which) {
        Matrix plus_a = a, minus_a = a, plus_b = b, minus_b = b;
        (which ? plus_b : plus_a)(i, t) += eps;
        (which ? minus_b : minus_a)(i, t) -= eps;
        const double numeric =
            (loss_of(plus_a, plus_b).loss - loss_of(minus_a, minus_b).loss) / (2.0 * double(eps));
        const double analytic = which ? g1(i, t) : g0(i, t);
        EXPECT_NEAR(analytic, numeric, 1e-4) << "pair " << i << " step " << t << " segment " << which;
        uncovered += analytic == 0.0;
      }
  EXPECT_GE(uncovered, 4 * pairs);  // the margins [0, 5) and [55, 60) are outside every crop
}

// A labelled store whose pairs the model can learn: segment 1 has larger first feature iff label 1.
PairStore labelled_store(int n, int length, int dim, Rng& rng) {
  SegmentPairs pairs(n, length, dim);
  std::vector<int> labels(n);
  for (int i = 0; i < n; ++i) {
    labels[i] = int(rng.integer(0, 1));
    for (int t = 0; t < length; ++t)
      for (int d = 0; d < dim; ++d) {
        pairs.first(int64_t(i) * length + t, d) = float(rng.uniform(-1, 1)) - (labels[i] ? 0.5f : -0.5f) * (d == 0);
        pairs.second(int64_t(i) * length + t, d) = float(rng.uniform(-1, 1)) + (labels[i] ? 0.5f : -0.5f) * (d == 0);
      }
  }
  PairStore store(length, dim, 1000, true);
  store.add(pairs, labels);
  return store;
}

RewardEnsembleConfig one_member() {
  RewardEnsembleConfig c;
  c.obs_dim = 3;
  c.action_dim = 1;
  c.members = 1;
  c.hidden = {16, 16};
  c.precision = nn::Precision::kFp32;
  return c;
}

TEST(QpaSchedule, StepsPerRoundAndEarlyStopOnTheRunningAccuracy) {
  Rng rng(11);
  const PairStore store = labelled_store(40, 50, 4, rng);
  SurfUpdateConfig u;
  u.reward_update = 2000;
  u.ssl = u.tda = false;
  u.crop = CropConfig{50, 50, 0};
  u.qpa_crops = true;
  u.qpa = QpaCropConfig{};
  {  // no early stop: ceil(2000 * 40 / 128) = 625 steps
    Rng init(1), train(2);
    RewardEnsemble ensemble(one_member(), init);
    u.iterations = 30;  // the formula is surf_iterations(); a short run here
    EXPECT_EQ(surf_update(ensemble, store, nullptr, u, train).steps, 30);
    EXPECT_EQ(surf_iterations(2000, 40, 128), 625);
  }
  {  // early stop: the easy task reaches 98 % running accuracy long before 625 steps
    Rng init(1), train(2);
    RewardEnsemble ensemble(one_member(), init);
    u.iterations = -1;
    u.stop_accuracy = 0.98;
    int64_t last_done = 0;
    double last_accuracy = 0.0;
    u.progress = [&](int64_t done, int64_t planned, double accuracy) {
      EXPECT_EQ(planned, 625);
      last_done = done;
      last_accuracy = accuracy;
    };
    const RewardUpdateStats stats = surf_update(ensemble, store, nullptr, u, train);
    EXPECT_LT(stats.steps, 625);
    EXPECT_EQ(stats.steps, last_done);
    EXPECT_GE(last_accuracy, 0.98);
    EXPECT_GE(stats.accuracy, 0.98);
  }
  {  // stop_accuracy 0: no early stop, every planned step runs (methods pebble_qpa_nostop / pebble_ppe_nostop)
    Rng init(1), train(2);
    RewardEnsemble ensemble(one_member(), init);
    u.iterations = -1;
    u.stop_accuracy = 0.0;
    u.progress = nullptr;
    EXPECT_EQ(surf_update(ensemble, store, nullptr, u, train).steps, 625);
  }
  // QPA's crops and TDA are one slot: both is an error.
  u.tda = true;
  u.crop = CropConfig{60, 50, 5};
  Rng init(1), train(2);
  RewardEnsemble ensemble(one_member(), init);
  EXPECT_THROW(surf_update(ensemble, store, nullptr, u, train), std::invalid_argument);
}

TEST(QpaSchedule, PebbleEpochsWithQpaCropsCountCropsInTheAccuracy) {
  Rng rng(12);
  const PairStore store = labelled_store(20, 50, 4, rng);
  PebbleUpdateConfig u;
  u.max_epochs = 3;
  u.stop_accuracy = 1.1;  // never
  u.qpa_crops = true;
  Rng init(1), train(2);
  RewardEnsemble ensemble(one_member(), init);
  const RewardUpdateStats stats = pebble_update(ensemble, store, u, train);
  EXPECT_EQ(stats.epochs, 3);
  EXPECT_GE(stats.accuracy, 0.0);
  EXPECT_LE(stats.accuracy, 1.0);  // correct crops / (pairs * 20)
  EXPECT_TRUE(std::isfinite(stats.labelled_loss));
}

}  // namespace
}  // namespace surf::reward
