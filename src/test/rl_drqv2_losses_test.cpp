// DrQ-v2 losses: every backward path against central finite differences on tiny shapes (the critic loss into
// the Q heads, the critic trunk, its feature input and through a small encoder; the actor loss through the
// critic into the policy and the actor trunk with the features detached), plus the sample and target formulas.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "surf/nn/drq_encoder.h"
#include "surf/rl/drqv2_losses.h"

namespace surf::rl {
namespace {

DrqNetShape tiny_shape(int input_dim = 12) {
  DrqNetShape s;
  s.input_dim = input_dim;
  s.feature_dim = 5;
  s.hidden = 8;
  s.action_dim = 2;
  s.hidden_activation = nn::Activation::kTanh;  // smooth: no kinks for the differences to straddle
  return s;
}

Matrix random(int64_t rows, int64_t cols, Rng& rng, double scale = 1.0) {
  Matrix m(rows, cols);
  for (int64_t i = 0; i < m.size(); ++i) m.data()[i] = static_cast<float>(rng.normal(0.0, scale));
  return m;
}

// Relative error (over `trials` sampled entries of every parameter) between the accumulated gradient and
// central differences of loss(); fails with the parameter's name when above tol.
void check_parameters(const std::vector<nn::Parameter*>& params, const std::function<double()>& loss, float h,
                      double tol, Rng& rng, int trials = 16) {
  for (nn::Parameter* p : params) {
    const Matrix analytic = p->grad();
    double diff = 0, norm = 0;
    for (int t = 0; t < trials; ++t) {
      const int64_t i = rng.integer(0, p->size() - 1);
      const float saved = p->value().data()[i];
      p->mutable_value().data()[i] = saved + h;
      const double up = loss();
      p->mutable_value().data()[i] = saved - h;
      const double down = loss();
      p->mutable_value().data()[i] = saved;
      const double numeric = (up - down) / (2.0 * h);
      diff += std::pow(analytic.data()[i] - numeric, 2);
      norm += numeric * numeric;
    }
    ASSERT_GT(norm, 1e-12) << p->name() << ": no gradient to compare";
    EXPECT_LT(std::sqrt(diff / norm), tol) << p->name();
  }
}

std::vector<nn::Parameter*> all_zero_grads(std::vector<nn::Parameter*> params) {
  for (nn::Parameter* p : params) p->zero_grad();
  return params;
}

TEST(DrqV2LossesTest, TruncatedNormalSampleClipsNoiseAndClampsAction) {
  Matrix mu(1, 4), noise(1, 4), a;
  mu << 0.0f, 0.5f, 0.9f, -0.2f;
  noise << 10.0f, -0.1f, 10.0f, 0.0f;
  truncated_normal_sample(mu, 0.5f, 0.3f, noise, a);
  EXPECT_FLOAT_EQ(a(0, 0), 0.3f);                // noise clipped to +0.3
  EXPECT_FLOAT_EQ(a(0, 1), 0.45f);               // 0.5 - 0.05, inside the clip
  EXPECT_FLOAT_EQ(a(0, 2), 1.0f - 1e-6f);        // 1.2 clamped to the action bound
  EXPECT_FLOAT_EQ(a(0, 3), -0.2f);
  truncated_normal_sample(mu, 0.5f, 0.0f, noise, a);  // acting: no noise clip
  EXPECT_FLOAT_EQ(a(0, 0), 1.0f - 1e-6f);
  EXPECT_THROW(truncated_normal_sample(mu, 0.5f, 0.3f, Matrix::Zero(2, 4), a), std::invalid_argument);
}

TEST(DrqV2LossesTest, CriticTargetIsRewardPlusDiscountedMinimum) {
  Rng rng(1);
  const DrqNetShape s = tiny_shape();
  DrqActor actor(s, rng);
  DrqCritic target(s, rng);
  const Matrix next = random(6, s.input_dim, rng), noise = random(6, 2, rng);
  const Matrix reward = random(6, 1, rng), discount = Matrix::Constant(6, 1, 0.97f);
  Matrix y, mu, a, q1, q2;
  drqv2_critic_target(actor, target, next, reward, discount, 0.4f, 0.3f, noise, y);
  actor.predict(next, mu);
  truncated_normal_sample(mu, 0.4f, 0.3f, noise, a);
  target.predict(next, a, q1, q2);
  for (int b = 0; b < 6; ++b) EXPECT_NEAR(y(b, 0), reward(b, 0) + 0.97f * std::min(q1(b, 0), q2(b, 0)), 1e-6);
  EXPECT_THROW(drqv2_critic_target(actor, target, next, Matrix::Zero(5, 1), discount, 0.4f, 0.3f, noise, y),
               std::invalid_argument);
}

TEST(DrqV2LossesTest, CriticLossGradientsHeadsTrunkAndFeatures) {
  Rng rng(3);
  const DrqNetShape s = tiny_shape();
  DrqCritic critic(s, rng);
  const int64_t batch = 10;
  Matrix features = random(batch, s.input_dim, rng), action = random(batch, 2, rng, 0.5);
  const Matrix y = random(batch, 1, rng);
  const std::vector<nn::Parameter*> params = all_zero_grads(critic.parameters());
  Matrix grad_features;
  const DrqCriticLoss r = drqv2_critic_loss(critic, features, action, y, true, &grad_features);
  const Matrix& q1 = critic.q1();
  const Matrix& q2 = critic.q2();
  EXPECT_NEAR(r.loss, ((q1 - y).squaredNorm() + (q2 - y).squaredNorm()) / batch, 1e-5 * r.loss);
  auto loss = [&] { return drqv2_critic_loss(critic, features, action, y, false).loss; };
  check_parameters(params, loss, 1e-2f, 2e-2, rng);  // trunk (Linear, LayerNorm gain / bias), Q1, Q2

  // The feature gradient is what the encoder learns from.
  ASSERT_EQ(grad_features.rows(), batch);
  ASSERT_EQ(grad_features.cols(), s.input_dim);
  double diff = 0, norm = 0;
  for (int64_t i = 0; i < features.size(); i += 3) {
    const float saved = features.data()[i], h = 1e-2f;
    features.data()[i] = saved + h;
    const double up = loss();
    features.data()[i] = saved - h;
    const double down = loss();
    features.data()[i] = saved;
    const double numeric = (up - down) / (2.0 * h);
    diff += std::pow(grad_features.data()[i] - numeric, 2);
    norm += numeric * numeric;
  }
  EXPECT_LT(std::sqrt(diff / norm), 2e-2);
}

TEST(DrqV2LossesTest, CriticLossGradientReachesTheEncoder) {
  Rng rng(5);
  nn::DrqEncoderSpec spec;  // DrQ-v2's structure, small: 3x19x17 -> 4x3x2 = 24 features
  spec.channels = 3;
  spec.height = 19;
  spec.width = 17;
  spec.filters = 4;
  nn::DrqEncoder enc(spec, rng, nn::Precision::kFp32);
  // Non-zero conv biases, so the ReLUs are not all at the same side of their kink.
  for (nn::Parameter* p : enc.parameters())
    if (p->value().rows() == 1)
      for (int64_t i = 0; i < p->size(); ++i) p->mutable_value().data()[i] = static_cast<float>(rng.normal(0, 0.1));
  const DrqNetShape s = tiny_shape(static_cast<int>(spec.output_dim()));
  DrqCritic critic(s, rng);
  const int64_t batch = 3;
  std::vector<uint8_t> frames(static_cast<size_t>(batch * spec.input_size()));
  for (uint8_t& v : frames) v = static_cast<uint8_t>(rng.integer(0, 255));
  const Matrix action = random(batch, 2, rng, 0.5), y = random(batch, 1, rng);

  const std::vector<nn::Parameter*> params = all_zero_grads(enc.parameters());
  critic.zero_grad();
  Matrix grad_features;
  drqv2_critic_loss(critic, enc.forward(frames, batch), action, y, true, &grad_features);
  enc.backward(grad_features);
  auto loss = [&] { return drqv2_critic_loss(critic, enc.forward(frames, batch), action, y, false).loss; };
  check_parameters(params, loss, 1e-3f, 5e-2, rng);
}

TEST(DrqV2LossesTest, ActorLossGradientsThroughTheCriticIntoPolicyAndTrunkOnly) {
  Rng rng(4);
  const DrqNetShape s = tiny_shape();
  DrqActor actor(s, rng);
  DrqCritic critic(s, rng);
  const int64_t batch = 16;
  const Matrix features = random(batch, s.input_dim, rng), noise = random(batch, 2, rng);
  const float sigma = 0.2f, clip = 0.3f;
  const std::vector<nn::Parameter*> params = all_zero_grads(actor.parameters());
  critic.zero_grad();
  const DrqActorLoss r = drqv2_actor_loss(actor, critic, features, sigma, clip, noise, true);
  EXPECT_NEAR(r.loss, -r.mean_min_q, 1e-12);
  // The straight-through clamp would make the differences disagree; this batch stays inside the bound.
  Matrix mu, a;
  actor.predict(features, mu);
  truncated_normal_sample(mu, sigma, clip, noise, a);
  ASSERT_LT(a.cwiseAbs().maxCoeff(), 1.0f - 1e-3f);
  for (const nn::Parameter* p : critic.parameters()) EXPECT_EQ(p->grad().norm(), 0.0f) << p->name();
  auto loss = [&] { return drqv2_actor_loss(actor, critic, features, sigma, clip, noise, false).loss; };
  check_parameters(params, loss, 1e-2f, 3e-2, rng);  // actor trunk (Linear, LayerNorm), policy layers
}

TEST(DrqV2LossesTest, BadShapesAreRefused) {
  Rng rng(6);
  const DrqNetShape s = tiny_shape();
  DrqCritic critic(s, rng);
  DrqActor actor(s, rng);
  EXPECT_THROW(critic.forward(Matrix::Zero(3, 11), Matrix::Zero(3, 2)), std::invalid_argument);
  EXPECT_THROW(critic.forward(Matrix::Zero(3, 12), Matrix::Zero(2, 2)), std::invalid_argument);
  EXPECT_THROW(actor.forward(Matrix::Zero(3, 13)), std::invalid_argument);
  EXPECT_THROW(drqv2_critic_loss(critic, Matrix::Zero(3, 12), Matrix::Zero(3, 2), Matrix::Zero(4, 1), false),
               std::invalid_argument);
  DrqNetShape bad = s;
  bad.action_dim = 0;
  EXPECT_THROW(DrqCritic(bad, rng), std::invalid_argument);
}

}  // namespace
}  // namespace surf::rl
