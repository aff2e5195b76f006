// EXT (docs/ppe.md §3): the KL of the shifted policy is exactly epsilon, the shift is the first-order optimum
// and increases M, g = 0 does not move, rows are independent, the full actor step.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"  // GCC 12 false positive in Eigen's AVX-512 kernels
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "surf/rl/proximal_exploration.h"

namespace surf::rl {
namespace {

using MatrixD = MatrixT<double>;
using MatrixF = MatrixT<float>;

// A random actor state in SAC's ranges: mean ~ N(0, 1), log std ~ U[-5, 2], and gradients of mixed scales.
struct Case {
  MatrixD mean, std, grad;
};

Case random_case(int rows, int dim, Rng& rng) {
  Case c{MatrixD(rows, dim), MatrixD(rows, dim), MatrixD(rows, dim)};
  for (int r = 0; r < rows; ++r) {
    const double grad_scale = std::pow(10.0, rng.uniform(-4.0, 2.0));
    for (int d = 0; d < dim; ++d) {
      c.mean(r, d) = rng.normal();
      c.std(r, d) = std::exp(rng.uniform(-5.0, 2.0));
      c.grad(r, d) = grad_scale * rng.normal();
    }
  }
  return c;
}

// A smooth coverage-like function of the action and its exact gradient: M(a) = 1 - exp(-(5/2)|a - c|^2).
struct Bump {
  Eigen::RowVectorXd centre;
  double value(const Eigen::RowVectorXd& a) const { return 1.0 - std::exp(-2.5 * (a - centre).squaredNorm()); }
  Eigen::RowVectorXd gradient(const Eigen::RowVectorXd& a) const {
    return 5.0 * std::exp(-2.5 * (a - centre).squaredNorm()) * (a - centre);
  }
};

TEST(ProximalExplorationTest, KlIsEpsilonForRandomInputs) {
  ProximalExplorationConfig config;
  Rng rng(1);
  for (double epsilon : {1e-4, 0.01, 1.0}) {
    config.epsilon = epsilon;
    const Case c = random_case(500, 6, rng);
    std::vector<bool> shifted;
    const MatrixD moved = proximal_mean<double>(c.mean, c.std, c.grad, config, &shifted);
    const Eigen::VectorXd kl = same_covariance_kl<double>(moved, c.mean, c.std);
    for (int r = 0; r < 500; ++r) {
      ASSERT_TRUE(shifted[r]);
      EXPECT_NEAR(kl(r), epsilon, 1e-10 * epsilon) << "row " << r;
    }
    // The agent's float path: epsilon up to float rounding of the moved mean, never meaningfully above it.
    const MatrixF mean_f = c.mean.cast<float>(), std_f = c.std.cast<float>(), grad_f = c.grad.cast<float>();
    const MatrixF moved_f = proximal_mean<float>(mean_f, std_f, grad_f, config);
    const Eigen::VectorXd kl_f = same_covariance_kl<float>(moved_f, mean_f, std_f);
    EXPECT_LT((kl_f.array() / epsilon - 1.0).abs().maxCoeff(), 2e-3);
  }
}

TEST(ProximalExplorationTest, ShiftIsTheFirstOrderOptimumUnderTheKlBound) {
  ProximalExplorationConfig config;
  Rng rng(2);
  const Case c = random_case(50, 4, rng);
  const MatrixD moved = proximal_mean<double>(c.mean, c.std, c.grad, config);
  for (int r = 0; r < 50; ++r) {
    const Eigen::RowVectorXd delta = moved.row(r) - c.mean.row(r), g = c.grad.row(r);
    const double gain = g.dot(delta);
    const double expected = std::sqrt(2 * config.epsilon) * std::sqrt((c.std.row(r).array().square() * g.array().square()).sum());
    EXPECT_NEAR(gain, expected, 1e-9 * expected);
    // Any other step on the same KL ellipsoid gains less (KKT: the optimum of a linear objective on it).
    for (int k = 0; k < 200; ++k) {
      Eigen::RowVectorXd z(4);
      for (int d = 0; d < 4; ++d) z(d) = rng.normal();
      const Eigen::RowVectorXd other = (std::sqrt(2 * config.epsilon) / z.norm()) * (z.array() * c.std.row(r).array()).matrix();
      EXPECT_LE(g.dot(other), gain * (1 + 1e-12));
    }
  }
}

TEST(ProximalExplorationTest, ShiftThroughTanhIncreasesCoverageUncertainty) {
  ProximalExplorationConfig config;
  Rng rng(3);
  const int rows = 200, dim = 3;
  MatrixD mean(rows, dim), std(rows, dim), grad_a(rows, dim);
  Bump bump{Eigen::RowVectorXd::Constant(dim, 0.2)};
  for (int r = 0; r < rows; ++r) {
    for (int d = 0; d < dim; ++d) {
      mean(r, d) = rng.normal(0.0, 0.8);
      std(r, d) = std::exp(rng.uniform(-3.0, 0.0));
    }
    grad_a.row(r) = bump.gradient(mean.row(r).array().tanh().matrix());
  }
  const MatrixD grad_u = pre_tanh_gradient<double>(mean, grad_a);
  const MatrixD moved = proximal_mean<double>(mean, std, grad_u, config);
  const double h = 1e-6;
  for (int r = 0; r < rows; ++r) {
    const Eigen::RowVectorXd u = mean.row(r), delta = moved.row(r) - mean.row(r);
    auto m_of_u = [&](const Eigen::RowVectorXd& x) { return bump.value(x.array().tanh().matrix()); };
    // The chain rule through tanh against central differences of u -> M(tanh u).
    for (int d = 0; d < dim; ++d) {
      Eigen::RowVectorXd up = u, down = u;
      up(d) += h;
      down(d) -= h;
      EXPECT_NEAR(grad_u(r, d), (m_of_u(up) - m_of_u(down)) / (2 * h), 1e-7);
    }
    // The directional derivative of M along the step is positive and equals g^T delta.
    const double directional = (m_of_u(u + h * delta) - m_of_u(u - h * delta)) / (2 * h);
    EXPECT_GT(directional, 0.0) << "row " << r;
    EXPECT_NEAR(directional, grad_u.row(r).dot(delta), 1e-7 + 1e-5 * std::abs(directional));
  }
}

TEST(ProximalExplorationTest, ZeroGradientDoesNotMove) {
  ProximalExplorationConfig config;
  Rng rng(4);
  Case c = random_case(6, 3, rng);
  c.grad.row(1).setZero();
  c.grad.row(4).setConstant(1e-12);  // below min_gradient_scale: noise, no direction
  std::vector<bool> shifted;
  const MatrixD moved = proximal_mean<double>(c.mean, c.std, c.grad, config, &shifted);
  const std::vector<bool> expected = {true, false, true, true, false, true};
  EXPECT_EQ(shifted, expected);
  EXPECT_EQ(moved.row(1), c.mean.row(1));
  EXPECT_EQ(moved.row(4), c.mean.row(4));
  EXPECT_NE(moved.row(0), c.mean.row(0));
  const MatrixD all_zero = MatrixD::Zero(6, 3);
  EXPECT_EQ(proximal_mean<double>(c.mean, c.std, all_zero, config), c.mean);
}

TEST(ProximalExplorationTest, BatchedRowsAreIndependent) {
  ProximalExplorationConfig config;
  Rng rng(5);
  const Case c = random_case(64, 5, rng);
  const MatrixF mean = c.mean.cast<float>(), std = c.std.cast<float>(), grad = c.grad.cast<float>();
  const MatrixF batched = proximal_mean<float>(mean, std, grad, config);
  for (int r = 0; r < 64; ++r) {
    const MatrixF one = proximal_mean<float>(mean.row(r), std.row(r), grad.row(r), config);
    EXPECT_EQ(one.row(0), batched.row(r)) << "row " << r;
  }
}

nn::MlpSpec actor_spec(int obs_dim, int action_dim) {
  nn::MlpSpec spec;
  spec.input_dim = obs_dim;
  spec.hidden = {16};
  spec.output_dim = 2 * action_dim;
  return spec;
}

TEST(ProximalExplorationTest, ActorStepShiftsTheActorsGaussianAndSamples) {
  Rng init(6);
  nn::Mlp actor(actor_spec(5, 3), init, nn::Precision::kFp32);
  MatrixF obs(40, 5);
  for (int i = 0; i < obs.size(); ++i) obs.data()[i] = static_cast<float>(init.normal());
  // Gradient of a bump around a fixed action, in float, as a Morse network would supply it.
  int calls = 0;
  const ActionGradient gradient = [&calls](const MatrixF& states, const MatrixF& actions) {
    ++calls;
    EXPECT_EQ(states.rows(), actions.rows());
    EXPECT_LE(actions.cwiseAbs().maxCoeff(), 1.0f);  // evaluated at tanh(mu_T), an action
    MatrixF g = actions.array() - 0.5f;
    return g;
  };
  ProximalExplorationConfig config;
  Rng rng_a(7), rng_b(7);
  const BehaviourActions a = proximal_actions(actor, obs, -5.0f, 2.0f, gradient, config, rng_a);
  const BehaviourActions b = proximal_actions(actor, obs, -5.0f, 2.0f, gradient, config, rng_b);
  EXPECT_EQ(calls, 2);
  EXPECT_EQ(a.action, b.action);  // deterministic for a seed
  const MatrixF output = actor.predict(obs);
  EXPECT_EQ(a.target_mean, output.leftCols(3));
  const MatrixF expected_std =
      (-5.0f + 3.5f * (output.rightCols(3).array().tanh() + 1.0f)).exp().matrix();
  EXPECT_LT((a.std - expected_std).cwiseAbs().maxCoeff(), 1e-6f);
  const Eigen::VectorXd kl = same_covariance_kl<float>(a.behaviour_mean, a.target_mean, a.std);
  EXPECT_LT((kl.array() / config.epsilon - 1.0).abs().maxCoeff(), 2e-3);
  EXPECT_LE(a.action.cwiseAbs().maxCoeff(), 1.0f);
  EXPECT_EQ(std::count(a.shifted.begin(), a.shifted.end(), true), 40);
  // With no gradient the behaviour policy is the actor itself.
  const ActionGradient none = [](const MatrixF& states, const MatrixF&) { return MatrixF::Zero(states.rows(), 3).eval(); };
  Rng rng_c(7);
  const BehaviourActions c = proximal_actions(actor, obs, -5.0f, 2.0f, none, config, rng_c);
  EXPECT_EQ(c.behaviour_mean, c.target_mean);
  EXPECT_NE(c.action, a.action);
}

TEST(ProximalExplorationTest, BadInputIsAClearError) {
  ProximalExplorationConfig config;
  const MatrixD m = MatrixD::Zero(2, 3), s = MatrixD::Ones(2, 3);
  EXPECT_THROW(proximal_mean<double>(m, s, MatrixD::Zero(2, 2), config), std::invalid_argument);
  EXPECT_THROW(proximal_mean<double>(m, MatrixD::Zero(2, 3), m, config), std::invalid_argument);  // std 0
  MatrixD nan_grad = m;
  nan_grad(0, 0) = std::nan("");
  EXPECT_THROW(proximal_mean<double>(m, s, nan_grad, config), std::invalid_argument);
  config.epsilon = 0;
  EXPECT_THROW(proximal_mean<double>(m, s, m, config), std::invalid_argument);
  Rng init(1);
  nn::Mlp actor(actor_spec(5, 3), init, nn::Precision::kFp32);
  const ActionGradient wrong = [](const MatrixF& states, const MatrixF&) { return MatrixF::Zero(states.rows(), 2).eval(); };
  EXPECT_THROW(proximal_actions(actor, MatrixF::Zero(4, 5), -5.0f, 2.0f, wrong, ProximalExplorationConfig{}, init),
               std::invalid_argument);
  EXPECT_THROW(proximal_actions(actor, MatrixF::Zero(4, 5), -5.0f, 2.0f, ActionGradient{}, ProximalExplorationConfig{},
                                init),
               std::invalid_argument);
}

}  // namespace
}  // namespace surf::rl
