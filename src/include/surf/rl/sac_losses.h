// The SAC losses of spec §7.3 as functions over the nets, each returning its value and (optionally)
// accumulating its gradient. Exposed separately so tests can check every gradient against finite differences.
#pragma once

#include "surf/nn/mlp.h"
#include "surf/rl/parallel_pair.h"
#include "surf/rl/tanh_gaussian.h"

namespace surf::rl {

using nn::Matrix;
using nn::Mlp;

// [obs | action] along columns, into `out` (resized; reusing its storage when the shape is unchanged).
void concat_columns(const Matrix& left, const Matrix& right, Matrix& out);
Matrix concat_columns(const Matrix& left, const Matrix& right);

// Buffers reused across calls so the update allocates nothing once shapes are fixed.
struct SacLossWorkspace {
  TanhGaussianSample<float> sample;
  Matrix obs_action, value1, value2, grad1, grad2, grad_action, grad_log_prob, grad_output;
};

// Critic loss MSE(Q1(s,a), y) + MSE(Q2(s,a), y); with backward, accumulates both critics' parameter
// gradients. With `pair`, the two critics run side by side (same results: each net's arithmetic is
// unchanged).
double critic_loss(Mlp& q1, Mlp& q2, const Matrix& obs_action, const Matrix& target, bool backward,
                   SacLossWorkspace* workspace = nullptr, ParallelPair* pair = nullptr);

struct ActorLossResult {
  double loss = 0;           // mean(alpha * log_prob - min(Q1, Q2)(s, a))
  double mean_log_prob = 0;  // for the temperature loss and the entropy log
  double mean_min_q = 0;
};

// Actor loss with a fixed reparameterisation noise [batch, A]. With backward, accumulates the actor's
// parameter gradients only (the critics' are left untouched; their input gradient gives dQ/da).
ActorLossResult actor_loss(Mlp& actor, Mlp& q1, Mlp& q2, const Matrix& obs, const Matrix& noise, float alpha,
                           float log_std_min, float log_std_max, bool backward,
                           SacLossWorkspace* workspace = nullptr, ParallelPair* pair = nullptr);

// Temperature loss alpha * (-mean_log_prob - target_entropy) with alpha = exp(log_alpha); returns the loss
// and writes d loss / d log_alpha.
double alpha_loss(float log_alpha, double mean_log_prob, float target_entropy, float* grad_log_alpha);

}  // namespace surf::rl
