// Bradley-Terry probability and loss, their gradients, and the masked segment sums through a real net.
#include "surf/reward/preference_loss.h"

#include <cmath>

#include <gtest/gtest.h>

#include "reward/pair_batch.h"
#include "surf/nn/mlp.h"

namespace surf::reward {
namespace {

TEST(PreferenceLoss, ProbabilityAndValuesByHand) {
  Eigen::VectorXd r0(3), r1(3);
  r0 << 1.0, 0.0, 2.0;
  r1 << 0.0, 0.0, 5.0;
  const Eigen::VectorXd p = second_preferred_probability(r0, r1);
  EXPECT_NEAR(p(0), 1 / (1 + std::exp(1.0)), 1e-12);
  EXPECT_NEAR(p(1), 0.5, 1e-12);
  EXPECT_NEAR(p(2), 1 / (1 + std::exp(-3.0)), 1e-12);
  // Hard CE: -log p(y) averaged.
  PreferenceLoss l = preference_loss(r0, r1, {0, 1, 1});
  const double expected = -(std::log(1 - p(0)) + std::log(p(1)) + std::log(p(2))) / 3;
  EXPECT_NEAR(l.loss, expected, 1e-12);
  EXPECT_EQ(l.correct, 2);  // pair 1 ties -> predicted 0, label 1: wrong
  // Equal label -> soft target (0.5, 0.5): -(0.5 log p + 0.5 log (1-p)).
  PreferenceLoss e = preference_loss(r0.head(1), r1.head(1), {-1});
  EXPECT_NEAR(e.loss, -0.5 * (std::log(p(0)) + std::log(1 - p(0))), 1e-12);
  EXPECT_EQ(e.correct, 1);  // -1 counts as label 0, predicted 0
  // Label margin m: target (1 - m, m) for y = 0.
  PreferenceLoss m = preference_loss(r0.head(1), r1.head(1), {0}, 0.1);
  EXPECT_NEAR(m.loss, -(0.9 * std::log(1 - p(0)) + 0.1 * std::log(p(0))), 1e-12);
  // Large logits stay finite.
  Eigen::VectorXd big0(1), big1(1);
  big0 << 500.0;
  big1 << -500.0;
  EXPECT_NEAR(preference_loss(big0, big1, {1}).loss, 1000.0, 1e-9);
}

TEST(PreferenceLoss, GradientMatchesFiniteDifferences) {
  Eigen::VectorXd r0(4), r1(4);
  r0 << 0.3, -1.2, 2.0, 0.0;
  r1 << -0.5, 0.7, 2.5, 0.1;
  const std::vector<int> labels = {0, 1, -1, 1};
  Eigen::VectorXf w(4);
  w << 1, 0.5, 1, 0;
  for (double margin : {0.0, 0.05}) {
    const PreferenceLoss l = preference_loss(r0, r1, labels, margin, &w);
    const double h = 1e-6;
    for (int i = 0; i < 4; ++i) {
      for (int which = 0; which < 2; ++which) {
        Eigen::VectorXd a = r0, b = r1;
        (which ? b : a)(i) += h;
        const double up = preference_loss(a, b, labels, margin, &w).loss;
        (which ? b : a)(i) -= 2 * h;
        const double down = preference_loss(a, b, labels, margin, &w).loss;
        const double fd = (up - down) / (2 * h);
        EXPECT_NEAR((which ? l.grad_second : l.grad_first)(i), fd, 1e-8) << i << " " << which;
      }
    }
  }
}

TEST(PreferenceLoss, MaskedLossDividesByWholeBatch) {
  Eigen::VectorXd r0 = Eigen::VectorXd::Zero(4), r1(4);
  r1 << 1, 2, 3, 4;
  Eigen::VectorXf mask(4);
  mask << 0, 1, 0, 0;
  const PreferenceLoss masked = preference_loss(r0, r1, {1, 1, 1, 1}, 0.0, &mask);
  const PreferenceLoss one = preference_loss(r0.segment(1, 1), r1.segment(1, 1), {1});
  EXPECT_NEAR(masked.loss, one.loss / 4, 1e-12);  // denominator 4, not 1
  EXPECT_EQ(masked.grad_first(0), 0.0);
  EXPECT_NEAR(masked.grad_second(1), one.grad_second(0) / 4, 1e-12);
}

TEST(PreferenceLoss, BadInput) {
  Eigen::VectorXd r(2);
  r << 0, 1;
  EXPECT_THROW(preference_loss(r, r, {0}), std::invalid_argument);
  EXPECT_THROW(preference_loss(r, r, {0, 2}), std::invalid_argument);
  EXPECT_THROW(preference_loss(r, r, {0, 1}, 0.5), std::invalid_argument);
  Eigen::VectorXd nan = r;
  nan(1) = NAN;
  EXPECT_THROW(preference_loss(nan, r, {0, 1}), std::invalid_argument);
}

// The chain masks -> segment sums -> loss -> per-step gradient -> backward, against finite differences of the
// loss recomputed with predict().
TEST(PairBatch, NetGradientThroughMaskedSumsMatchesFiniteDifferences) {
  const int length = 6, dim = 3;
  PairStore store(length, dim, 10, true);
  Rng rng(3);
  SegmentPairs pairs(3, length, dim);
  for (int64_t r = 0; r < pairs.first.rows(); ++r)
    for (int c = 0; c < dim; ++c) {
      pairs.first(r, c) = float(rng.normal());
      pairs.second(r, c) = float(rng.normal());
    }
  store.add(pairs, {0, 1, -1});
  nn::MlpSpec spec;
  spec.input_dim = dim;
  spec.hidden = {7};
  spec.output_dim = 1;
  spec.hidden_activation = nn::Activation::kTanh;  // smooth: no kinks for the finite differences
  spec.output_activation = nn::Activation::kTanh;
  spec.init = nn::Init::kTorchDefault;
  nn::Mlp net(spec, rng, nn::Precision::kFp32);
  CropConfig crop{6, 4, 1};
  const CropMasks masks = sample_crop_masks(3, crop, rng);
  const std::vector<int64_t> order = {2, 0, 1};
  const std::vector<int> labels = {-1, 0, 1};
  detail::Block block;
  detail::gather(store, order, 0, 3, 4, block);  // one zero padding pair
  ASSERT_EQ(block.input.rows(), 2 * 4 * length);
  auto loss_of = [&](nn::Mlp& m) {
    const Matrix out = m.predict(block.input);
    Eigen::VectorXd r0, r1;
    detail::sums(out, block, &masks, r0, r1);
    return preference_loss(r0, r1, labels).loss;
  };
  const Matrix& out = net.forward(block.input);
  Eigen::VectorXd r0, r1;
  detail::sums(out, block, &masks, r0, r1);
  const PreferenceLoss loss = preference_loss(r0, r1, labels);
  EXPECT_NEAR(loss.loss, loss_of(net), 1e-6);
  detail::scatter(loss, 2.0, &masks, block);  // scale 2: gradient of 2 * loss
  net.zero_grad();
  net.backward(block.grad, nn::GradMode::kParamsOnly);
  int checked = 0;
  for (nn::Parameter* p : net.parameters()) {
    for (int64_t k = 0; k < p->size(); k += 3) {
      const float saved = p->value().data()[k];
      const float h = 1e-2f;
      p->mutable_value().data()[k] = saved + h;
      const double up = loss_of(net);
      p->mutable_value().data()[k] = saved - h;
      const double down = loss_of(net);
      p->mutable_value().data()[k] = saved;
      const double fd = 2.0 * (up - down) / (2 * h);
      EXPECT_NEAR(p->grad().data()[k], fd, 2e-3 + 2e-2 * std::abs(fd)) << p->name() << "[" << k << "]";
      ++checked;
    }
  }
  EXPECT_GT(checked, 10);
}

}  // namespace
}  // namespace surf::reward
