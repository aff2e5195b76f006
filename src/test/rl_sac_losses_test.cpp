// SAC critic, actor and temperature losses: analytic gradients against central finite differences.
// GCC 12 reports a false -Wmaybe-uninitialized inside Eigen's AVX-512 kernels used below.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <gtest/gtest.h>

#include <cmath>

#include "surf/rl/sac_losses.h"

namespace surf::rl {
namespace {

nn::MlpSpec smooth_spec(int in, int out) {
  nn::MlpSpec spec;
  spec.input_dim = in;
  spec.hidden = {16, 16};
  spec.output_dim = out;
  spec.hidden_activation = nn::Activation::kTanh;  // smooth, so float differences are well behaved
  spec.init = nn::Init::kTorchDefault;
  return spec;
}

Matrix random(int rows, int cols, Rng& rng) {
  Matrix m(rows, cols);
  for (int i = 0; i < m.size(); ++i) m.data()[i] = static_cast<float>(rng.normal());
  return m;
}

// Compares each parameter gradient of `net` with central differences of `loss()` (float nets, h = 1e-2 /
// 1e-3).
template <typename Loss>
void check_net(Mlp& net, Loss loss, float h, double tol, Rng& rng) {
  for (nn::Parameter* p : net.parameters()) {
    const Matrix analytic = p->grad();
    const double scale = std::max(1e-3, static_cast<double>(analytic.cwiseAbs().maxCoeff()));
    for (int trial = 0; trial < 12; ++trial) {
      const int i = static_cast<int>(rng.integer(0, p->size() - 1));
      const float saved = p->value().data()[i];
      p->mutable_value().data()[i] = saved + h;
      const double up = loss();
      p->mutable_value().data()[i] = saved - h;
      const double down = loss();
      p->mutable_value().data()[i] = saved;
      const double numeric = (up - down) / (2.0 * h);
      EXPECT_NEAR(analytic.data()[i], numeric, tol * scale) << p->name() << " entry " << i;
    }
  }
}

TEST(SacLossesTest, CriticLossGradient) {
  Rng rng(3);
  Mlp q1(smooth_spec(6, 1), rng, nn::Precision::kFp32), q2(smooth_spec(6, 1), rng, nn::Precision::kFp32);
  const Matrix sa = random(16, 6, rng), y = random(16, 1, rng);
  q1.zero_grad();
  q2.zero_grad();
  const double loss = critic_loss(q1, q2, sa, y, true);
  const Matrix v1 = q1.predict(sa), v2 = q2.predict(sa);
  EXPECT_NEAR(loss, ((v1 - y).squaredNorm() + (v2 - y).squaredNorm()) / 16.0, 1e-5 * loss);
  auto value = [&] { return critic_loss(q1, q2, sa, y, false); };
  check_net(q1, value, 1e-2f, 2e-2, rng);
  check_net(q2, value, 1e-2f, 2e-2, rng);
}

TEST(SacLossesTest, ActorLossGradientLeavesCriticsAlone) {
  Rng rng(4);
  const int obs_dim = 5, act_dim = 2, batch = 32;
  Mlp actor(smooth_spec(obs_dim, 2 * act_dim), rng, nn::Precision::kFp32);
  Mlp q1(smooth_spec(obs_dim + act_dim, 1), rng, nn::Precision::kFp32);
  Mlp q2(smooth_spec(obs_dim + act_dim, 1), rng, nn::Precision::kFp32);
  const Matrix obs = random(batch, obs_dim, rng), noise = random(batch, act_dim, rng);
  const float alpha = 0.3f;
  actor.zero_grad();
  q1.zero_grad();
  q2.zero_grad();
  const ActorLossResult r = actor_loss(actor, q1, q2, obs, noise, alpha, -5.0f, 2.0f, true);
  EXPECT_NEAR(r.loss, alpha * r.mean_log_prob - r.mean_min_q, 1e-9);
  for (const nn::Parameter* p : q1.parameters()) EXPECT_EQ(p->grad().norm(), 0.0f);
  for (const nn::Parameter* p : q2.parameters()) EXPECT_EQ(p->grad().norm(), 0.0f);
  auto value = [&] { return actor_loss(actor, q1, q2, obs, noise, alpha, -5.0f, 2.0f, false).loss; };
  check_net(actor, value, 1e-3f, 3e-2, rng);
}

TEST(SacLossesTest, AlphaLossGradient) {
  float grad = 0;
  const double loss = alpha_loss(std::log(0.1f), -1.5, -2.0f, &grad);
  EXPECT_NEAR(loss, 0.1 * (1.5 + 2.0), 1e-6);
  const double h = 1e-3;
  const double numeric = (alpha_loss(std::log(0.1f) + h, -1.5, -2.0f, nullptr) -
                          alpha_loss(std::log(0.1f) - h, -1.5, -2.0f, nullptr)) /
                         (2 * h);
  EXPECT_NEAR(grad, numeric, 1e-4);
}

}  // namespace
}  // namespace surf::rl
