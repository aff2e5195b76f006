// The tanh-Gaussian policy math in double against closed forms and central finite differences.
// GCC 12 reports a false -Wmaybe-uninitialized inside Eigen's AVX-512 kernels used below.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <gtest/gtest.h>

#include <cmath>

#include "surf/common/rng.h"
#include "surf/rl/tanh_gaussian.h"

namespace surf::rl {
namespace {

using MatrixD = MatrixT<double>;

MatrixD random(int rows, int cols, Rng& rng, double scale) {
  MatrixD m(rows, cols);
  for (int i = 0; i < m.size(); ++i) m.data()[i] = rng.normal(0.0, scale);
  return m;
}

TEST(TanhGaussianTest, LogProbMatchesNaiveFormulaAndBounds) {
  Rng rng(1);
  const MatrixD out = random(6, 8, rng, 1.5), noise = random(6, 4, rng, 1.0);
  TanhGaussianSample<double> s;
  tanh_gaussian_sample<double>(out, noise, -5.0, 2.0, s);
  for (int b = 0; b < 6; ++b) {
    double expected = 0;
    for (int d = 0; d < 4; ++d) {
      const double log_std = -5.0 + 3.5 * (std::tanh(out(b, 4 + d)) + 1.0);
      EXPECT_NEAR(s.log_std(b, d), log_std, 1e-12);
      EXPECT_GE(s.log_std(b, d), -5.0);
      EXPECT_LE(s.log_std(b, d), 2.0);
      const double sigma = std::exp(log_std), x = out(b, d) + sigma * noise(b, d);
      EXPECT_NEAR(s.action(b, d), std::tanh(x), 1e-12);
      const double gaussian =
          -0.5 * std::pow((x - out(b, d)) / sigma, 2) - log_std - 0.5 * std::log(2 * M_PI);
      expected += gaussian - 2.0 * std::log(1.0 / std::cosh(x));  // log(1 - tanh^2 x) = 2 log sech x
    }
    EXPECT_NEAR(s.log_prob(b, 0), expected, 1e-9 * std::max(1.0, std::abs(expected)));
  }
}

TEST(TanhGaussianTest, StableForLargePreTanh) {
  MatrixD out(1, 2), noise(1, 1);
  out << 30.0, 0.0;  // tanh(30) == 1 in double: the naive log(1 - a^2) is -inf, the stable form is finite
  noise << 0.0;
  TanhGaussianSample<double> s;
  tanh_gaussian_sample<double>(out, noise, -5.0, 2.0, s);
  EXPECT_TRUE(std::isfinite(s.log_prob(0, 0)));
  // log(1 - tanh^2 x) ~ 2 ln 2 - 2|x| for large |x|
  const double log_std = -5.0 + 3.5;
  const double expected = -log_std - 0.5 * std::log(2 * M_PI) - (2 * std::log(2.0) - 60.0);
  EXPECT_NEAR(s.log_prob(0, 0), expected, 1e-9);
}

TEST(TanhGaussianTest, BackwardMatchesFiniteDifferences) {
  Rng rng(2);
  const int batch = 5, dim = 3;
  const MatrixD out = random(batch, 2 * dim, rng, 1.0), noise = random(batch, dim, rng, 1.0);
  const MatrixD wa = random(batch, dim, rng, 1.0), wl = random(batch, 1, rng, 1.0);
  // L = sum(action .* wa) + sum(log_prob .* wl)
  auto loss = [&](const MatrixD& o) {
    TanhGaussianSample<double> s;
    tanh_gaussian_sample<double>(o, noise, -5.0, 2.0, s);
    return (s.action.array() * wa.array()).sum() + (s.log_prob.array() * wl.array()).sum();
  };
  TanhGaussianSample<double> s;
  tanh_gaussian_sample<double>(out, noise, -5.0, 2.0, s);
  MatrixD grad;
  tanh_gaussian_backward<double>(s, noise, wa, wl, -5.0, 2.0, grad);
  ASSERT_EQ(grad.rows(), batch);
  ASSERT_EQ(grad.cols(), 2 * dim);
  const double h = 1e-6;
  for (int i = 0; i < out.size(); ++i) {
    MatrixD up = out, down = out;
    up.data()[i] += h;
    down.data()[i] -= h;
    const double numeric = (loss(up) - loss(down)) / (2 * h);
    EXPECT_NEAR(grad.data()[i], numeric, 1e-6 * std::max(1.0, std::abs(numeric))) << "entry " << i;
  }
}

}  // namespace
}  // namespace surf::rl
