// GCC 12 reports a false -Wmaybe-uninitialized inside Eigen's AVX-512 min/max/tanh kernels.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

#include "surf/rl/sac_losses.h"

#include <cmath>

#include "surf/common/check.h"
#include "surf/nn/loss.h"

namespace surf::rl {

void concat_columns(const Matrix& left, const Matrix& right, Matrix& out) {
  require(left.rows() == right.rows(),
          str("concat_columns: ", left.rows(), " rows vs ", right.rows(), " rows"));
  out.resize(left.rows(), left.cols() + right.cols());
  out.leftCols(left.cols()) = left;
  out.rightCols(right.cols()) = right;
}

Matrix concat_columns(const Matrix& left, const Matrix& right) {
  Matrix out;
  concat_columns(left, right, out);
  return out;
}

namespace {

// Runs both jobs, side by side when a pair runner is given.
template <typename First, typename Second>
void both(ParallelPair* pair, First&& first, Second&& second) {
  if (pair) {
    pair->run(first, second);
  } else {
    first();
    second();
  }
}

}  // namespace

double critic_loss(Mlp& q1, Mlp& q2, const Matrix& obs_action, const Matrix& target, bool backward,
                   SacLossWorkspace* workspace, ParallelPair* pair) {
  SacLossWorkspace local;
  SacLossWorkspace& w = workspace ? *workspace : local;
  double loss1 = 0, loss2 = 0;
  both(
      pair,
      [&] {
        loss1 = nn::mse_loss(q1.forward(obs_action), target, backward ? &w.grad1 : nullptr);
        if (backward) q1.backward(w.grad1, nn::GradMode::kParamsOnly);
      },
      [&] {
        loss2 = nn::mse_loss(q2.forward(obs_action), target, backward ? &w.grad2 : nullptr);
        if (backward) q2.backward(w.grad2, nn::GradMode::kParamsOnly);
      });
  return loss1 + loss2;
}

ActorLossResult actor_loss(Mlp& actor, Mlp& q1, Mlp& q2, const Matrix& obs, const Matrix& noise, float alpha,
                           float log_std_min, float log_std_max, bool backward, SacLossWorkspace* workspace,
                           ParallelPair* pair) {
  SacLossWorkspace local;
  SacLossWorkspace& w = workspace ? *workspace : local;
  const int64_t batch = obs.rows(), dim = actor.spec().output_dim / 2;
  require(noise.rows() == batch && noise.cols() == dim,
          str("actor_loss: noise is ", noise.rows(), "x", noise.cols(), ", expected ", batch, "x", dim));
  tanh_gaussian_sample<float>(actor.forward(obs), noise, log_std_min, log_std_max, w.sample);
  concat_columns(obs, w.sample.action, w.obs_action);
  both(
      pair, [&] { w.value1 = q1.forward(w.obs_action); }, [&] { w.value2 = q2.forward(w.obs_action); });
  ActorLossResult result;
  result.mean_log_prob = w.sample.log_prob.cast<double>().mean();
  result.mean_min_q = w.value1.cwiseMin(w.value2).cast<double>().mean();
  result.loss = alpha * result.mean_log_prob - result.mean_min_q;
  if (!backward) return result;

  // d loss / d min_q = -1/B, routed to whichever critic is the minimum (ties to Q1).
  const float scale = -1.0f / static_cast<float>(batch);
  w.grad1.resize(batch, 1);
  w.grad2.resize(batch, 1);
  for (int64_t b = 0; b < batch; ++b) {
    const bool first = w.value1(b, 0) <= w.value2(b, 0);
    w.grad1(b, 0) = first ? scale : 0.0f;
    w.grad2(b, 0) = first ? 0.0f : scale;
  }
  const Matrix* input_grad1 = nullptr;
  const Matrix* input_grad2 = nullptr;
  both(
      pair, [&] { input_grad1 = &q1.backward(w.grad1, nn::GradMode::kInputOnly); },
      [&] { input_grad2 = &q2.backward(w.grad2, nn::GradMode::kInputOnly); });
  w.grad_action = input_grad1->rightCols(dim) + input_grad2->rightCols(dim);
  w.grad_log_prob.setConstant(batch, 1, alpha / static_cast<float>(batch));
  tanh_gaussian_backward<float>(w.sample, noise, w.grad_action, w.grad_log_prob, log_std_min, log_std_max,
                                w.grad_output);
  actor.backward(w.grad_output, nn::GradMode::kParamsOnly);
  return result;
}

double alpha_loss(float log_alpha, double mean_log_prob, float target_entropy, float* grad_log_alpha) {
  const double alpha = std::exp(static_cast<double>(log_alpha));
  const double loss = alpha * (-mean_log_prob - target_entropy);
  if (grad_log_alpha) *grad_log_alpha = static_cast<float>(loss);  // d(alpha c)/d log_alpha = alpha c
  return loss;
}

}  // namespace surf::rl
