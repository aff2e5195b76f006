#include "surf/rl/proximal_exploration.h"

#include <algorithm>
#include <cmath>

#include "surf/common/check.h"

namespace surf::rl {

void ProximalExplorationConfig::validate() const {
  require(std::isfinite(epsilon) && epsilon > 0, str("proximal exploration: epsilon must be > 0, got ", epsilon));
  require(std::isfinite(min_gradient_scale) && min_gradient_scale >= 0,
          str("proximal exploration: min_gradient_scale must be >= 0, got ", min_gradient_scale));
}

namespace {

template <typename Scalar>
void require_same_shape(const MatrixT<Scalar>& a, const MatrixT<Scalar>& b, const char* what) {
  require(a.rows() == b.rows() && a.cols() == b.cols(),
          str("proximal exploration: ", what, " shapes differ (", a.rows(), "x", a.cols(), " vs ", b.rows(), "x",
              b.cols(), ")"));
  require(a.allFinite() && b.allFinite(), str("proximal exploration: ", what, " contain NaN or infinite values"));
}

}  // namespace

template <typename Scalar>
MatrixT<Scalar> pre_tanh_gradient(const MatrixT<Scalar>& pre_tanh_mean, const MatrixT<Scalar>& action_gradient) {
  require_same_shape(pre_tanh_mean, action_gradient, "pre-tanh mean and action gradient");
  const auto t = pre_tanh_mean.array().tanh();
  return (action_gradient.array() * (Scalar(1) - t * t)).matrix();
}

template <typename Scalar>
MatrixT<Scalar> proximal_mean(const MatrixT<Scalar>& mean, const MatrixT<Scalar>& std, const MatrixT<Scalar>& gradient,
                              const ProximalExplorationConfig& config, std::vector<bool>* shifted) {
  config.validate();
  require_same_shape(mean, std, "mean and std");
  require_same_shape(mean, gradient, "mean and gradient");
  require((std.array() > Scalar(0)).all(), "proximal exploration: std must be > 0 everywhere");
  const double step = std::sqrt(2.0 * config.epsilon);
  MatrixT<Scalar> out = mean;
  if (shifted) shifted->assign(static_cast<size_t>(mean.rows()), false);
  for (Eigen::Index r = 0; r < mean.rows(); ++r) {
    // Sigma g and the Mahalanobis length sqrt(g^T Sigma g) of the row, in double.
    double quad = 0;
    for (Eigen::Index d = 0; d < mean.cols(); ++d) {
      const double s = std(r, d), g = gradient(r, d);
      quad += s * s * g * g;
    }
    const double scale = std::sqrt(quad);
    if (!(scale > config.min_gradient_scale)) continue;  // g ~ 0: no direction to move in
    for (Eigen::Index d = 0; d < mean.cols(); ++d) {
      const double s = std(r, d);
      out(r, d) = static_cast<Scalar>(static_cast<double>(mean(r, d)) + step * s * s * gradient(r, d) / scale);
    }
    if (shifted) (*shifted)[static_cast<size_t>(r)] = true;
  }
  return out;
}

template <typename Scalar>
Eigen::VectorXd same_covariance_kl(const MatrixT<Scalar>& mean_a, const MatrixT<Scalar>& mean_b,
                                   const MatrixT<Scalar>& std) {
  require_same_shape(mean_a, mean_b, "means");
  require_same_shape(mean_a, std, "mean and std");
  const auto z = ((mean_a.template cast<double>() - mean_b.template cast<double>()).array() /
                  std.template cast<double>().array());
  return 0.5 * z.square().rowwise().sum().matrix();
}

BehaviourActions proximal_actions(nn::Mlp& actor, const MatrixT<float>& obs, float log_std_min, float log_std_max,
                                  const ActionGradient& gradient, const ProximalExplorationConfig& config, Rng& rng) {
  config.validate();
  require(static_cast<bool>(gradient), "proximal exploration: no action-gradient function given");
  require(actor.spec().output_dim % 2 == 0,
          str("proximal exploration: the actor's output (", actor.spec().output_dim, ") is not [mean | log-std]"));
  const MatrixT<float> output = actor.predict(obs);
  const Eigen::Index n = obs.rows(), dim = output.cols() / 2;
  // SAC's own formula for mean and std (zero noise: only those two are used).
  TanhGaussianSample<float> target;
  tanh_gaussian_sample<float>(output, MatrixT<float>::Zero(n, dim), log_std_min, log_std_max, target);
  BehaviourActions out;
  out.target_mean = target.mean;
  out.std = target.std;
  const MatrixT<float> mean_action = target.mean.array().tanh().matrix();
  const MatrixT<float> grad_action = gradient(obs, mean_action);
  require(grad_action.rows() == n && grad_action.cols() == dim,
          str("proximal exploration: the action gradient is ", grad_action.rows(), "x", grad_action.cols(),
              ", expected ", n, "x", dim));
  const MatrixT<float> grad_u = pre_tanh_gradient<float>(target.mean, grad_action);
  out.behaviour_mean = proximal_mean<float>(target.mean, target.std, grad_u, config, &out.shifted);
  out.action.resize(n, dim);
  for (Eigen::Index r = 0; r < n; ++r) {
    for (Eigen::Index d = 0; d < dim; ++d) {
      const float x = out.behaviour_mean(r, d) + out.std(r, d) * static_cast<float>(rng.normal());
      out.action(r, d) = std::min(1.0f, std::max(-1.0f, std::tanh(x)));
    }
  }
  return out;
}

template MatrixT<float> pre_tanh_gradient<float>(const MatrixT<float>&, const MatrixT<float>&);
template MatrixT<double> pre_tanh_gradient<double>(const MatrixT<double>&, const MatrixT<double>&);
template MatrixT<float> proximal_mean<float>(const MatrixT<float>&, const MatrixT<float>&, const MatrixT<float>&,
                                             const ProximalExplorationConfig&, std::vector<bool>*);
template MatrixT<double> proximal_mean<double>(const MatrixT<double>&, const MatrixT<double>&,
                                               const MatrixT<double>&, const ProximalExplorationConfig&,
                                               std::vector<bool>*);
template Eigen::VectorXd same_covariance_kl<float>(const MatrixT<float>&, const MatrixT<float>&,
                                                   const MatrixT<float>&);
template Eigen::VectorXd same_covariance_kl<double>(const MatrixT<double>&, const MatrixT<double>&,
                                                    const MatrixT<double>&);

}  // namespace surf::rl
