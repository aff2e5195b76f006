// GCC 12 reports a false -Wmaybe-uninitialized inside Eigen's AVX-512 tanh/exp kernels.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

#include "surf/rl/tanh_gaussian.h"

#include <algorithm>
#include <cmath>

namespace surf::rl {

template <typename Scalar>
void tanh_gaussian_sample(const MatrixT<Scalar>& actor_output, const MatrixT<Scalar>& noise,
                          Scalar log_std_min, Scalar log_std_max, TanhGaussianSample<Scalar>& out) {
  const Eigen::Index batch = actor_output.rows(), dim = actor_output.cols() / 2;
  out.mean = actor_output.leftCols(dim);
  out.tanh_u = actor_output.rightCols(dim).array().tanh().matrix();
  out.log_std =
      (log_std_min + Scalar(0.5) * (log_std_max - log_std_min) * (out.tanh_u.array() + Scalar(1))).matrix();
  out.std = out.log_std.array().exp().matrix();
  out.pre_tanh = (out.mean.array() + out.std.array() * noise.array()).matrix();
  out.action = out.pre_tanh.array().tanh().matrix();
  const Scalar half_log_2pi = Scalar(0.5 * std::log(2.0 * M_PI)), ln2 = Scalar(std::log(2.0));
  out.log_prob.resize(batch, 1);
  for (Eigen::Index b = 0; b < batch; ++b) {
    Scalar total = 0;
    for (Eigen::Index d = 0; d < dim; ++d) {
      const Scalar x = out.pre_tanh(b, d), e = noise(b, d);
      const Scalar z = Scalar(-2) * x;  // stable softplus(z) = max(z, 0) + log1p(exp(-|z|))
      const Scalar softplus = std::max(z, Scalar(0)) + std::log1p(std::exp(-std::abs(z)));
      total += -Scalar(0.5) * e * e - out.log_std(b, d) - half_log_2pi - Scalar(2) * (ln2 - x - softplus);
    }
    out.log_prob(b, 0) = total;
  }
}

template <typename Scalar>
void tanh_gaussian_backward(const TanhGaussianSample<Scalar>& s, const MatrixT<Scalar>& noise,
                            const MatrixT<Scalar>& grad_action, const MatrixT<Scalar>& grad_log_prob,
                            Scalar log_std_min, Scalar log_std_max, MatrixT<Scalar>& grad_actor_output) {
  const Eigen::Index batch = s.action.rows(), dim = s.action.cols();
  grad_actor_output.resize(batch, 2 * dim);
  const Scalar half_range = Scalar(0.5) * (log_std_max - log_std_min);
  for (Eigen::Index b = 0; b < batch; ++b) {
    const Scalar glp = grad_log_prob(b, 0);
    for (Eigen::Index d = 0; d < dim; ++d) {
      const Scalar a = s.action(b, d);
      // d log_prob / dx = 2 tanh(x) (from the squash correction); d action / dx = 1 - tanh(x)^2.
      const Scalar grad_x = grad_action(b, d) * (Scalar(1) - a * a) + glp * Scalar(2) * a;
      const Scalar grad_log_std = grad_x * s.std(b, d) * noise(b, d) - glp;
      // log_std = lo + half_range (tanh(u) + 1)  =>  d/du = half_range (1 - tanh(u)^2)
      const Scalar tanh_u = s.tanh_u(b, d);
      grad_actor_output(b, d) = grad_x;
      grad_actor_output(b, dim + d) = grad_log_std * half_range * (Scalar(1) - tanh_u * tanh_u);
    }
  }
}

template void tanh_gaussian_sample<float>(const MatrixT<float>&, const MatrixT<float>&, float, float,
                                          TanhGaussianSample<float>&);
template void tanh_gaussian_sample<double>(const MatrixT<double>&, const MatrixT<double>&, double, double,
                                           TanhGaussianSample<double>&);
template void tanh_gaussian_backward<float>(const TanhGaussianSample<float>&, const MatrixT<float>&,
                                            const MatrixT<float>&, const MatrixT<float>&, float, float,
                                            MatrixT<float>&);
template void tanh_gaussian_backward<double>(const TanhGaussianSample<double>&, const MatrixT<double>&,
                                             const MatrixT<double>&, const MatrixT<double>&, double, double,
                                             MatrixT<double>&);

}  // namespace surf::rl
