// GCC 12 reports a false -Wmaybe-uninitialized inside Eigen's AVX-512 min/max/tanh kernels.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

#include "surf/rl/sac_losses.h"

#include <cmath>

#include "surf/common/check.h"
#include "surf/nn/loss.h"

namespace surf::rl {

Matrix concat_columns(const Matrix& left, const Matrix& right) {
  require(left.rows() == right.rows(),
          str("concat_columns: ", left.rows(), " rows vs ", right.rows(), " rows"));
  Matrix out(left.rows(), left.cols() + right.cols());
  out.leftCols(left.cols()) = left;
  out.rightCols(right.cols()) = right;
  return out;
}

double critic_loss(Mlp& q1, Mlp& q2, const Matrix& obs_action, const Matrix& target, bool backward) {
  Matrix grad;
  double loss = nn::mse_loss(q1.forward(obs_action), target, backward ? &grad : nullptr);
  if (backward) q1.backward(grad, nn::GradMode::kParamsOnly);
  loss += nn::mse_loss(q2.forward(obs_action), target, backward ? &grad : nullptr);
  if (backward) q2.backward(grad, nn::GradMode::kParamsOnly);
  return loss;
}

ActorLossResult actor_loss(Mlp& actor, Mlp& q1, Mlp& q2, const Matrix& obs, const Matrix& noise, float alpha,
                           float log_std_min, float log_std_max, bool backward) {
  const int64_t batch = obs.rows(), dim = actor.spec().output_dim / 2;
  require(noise.rows() == batch && noise.cols() == dim,
          str("actor_loss: noise is ", noise.rows(), "x", noise.cols(), ", expected ", batch, "x", dim));
  TanhGaussianSample<float> sample;
  tanh_gaussian_sample<float>(actor.forward(obs), noise, log_std_min, log_std_max, sample);
  const Matrix obs_action = concat_columns(obs, sample.action);
  const Matrix value1 = q1.forward(obs_action);
  const Matrix value2 = q2.forward(obs_action);
  const Matrix min_q = value1.cwiseMin(value2);
  ActorLossResult result;
  result.mean_log_prob = sample.log_prob.cast<double>().mean();
  result.mean_min_q = min_q.cast<double>().mean();
  result.loss = alpha * result.mean_log_prob - result.mean_min_q;
  if (!backward) return result;

  // d loss / d min_q = -1/B, routed to whichever critic is the minimum (ties to Q1).
  const float scale = -1.0f / static_cast<float>(batch);
  const Matrix grad1 = (value1.array() <= value2.array()).select(Matrix::Constant(batch, 1, scale), 0.0f);
  const Matrix grad2 = (value1.array() <= value2.array()).select(Matrix::Zero(batch, 1), scale);
  Matrix grad_action = q1.backward(grad1, nn::GradMode::kInputOnly).rightCols(dim);
  grad_action += q2.backward(grad2, nn::GradMode::kInputOnly).rightCols(dim);
  const Matrix grad_log_prob = Matrix::Constant(batch, 1, alpha / static_cast<float>(batch));
  Matrix grad_output;
  tanh_gaussian_backward<float>(sample, noise, grad_action, grad_log_prob, log_std_min, log_std_max, grad_output);
  actor.backward(grad_output, nn::GradMode::kParamsOnly);
  return result;
}

double alpha_loss(float log_alpha, double mean_log_prob, float target_entropy, float* grad_log_alpha) {
  const double alpha = std::exp(static_cast<double>(log_alpha));
  const double loss = alpha * (-mean_log_prob - target_entropy);
  if (grad_log_alpha) *grad_log_alpha = static_cast<float>(loss);  // d(alpha c)/d log_alpha = alpha c
  return loss;
}

}  // namespace surf::rl
