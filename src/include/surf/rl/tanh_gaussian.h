// The SAC policy distribution: diagonal Gaussian squashed by tanh, log-std bounded by a tanh rescale.
// Templates over the scalar (float and double are instantiated) so tests can check the math in double.
#pragma once

#include <Eigen/Core>

namespace surf::rl {

template <typename Scalar>
using MatrixT = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

template <typename Scalar>
struct TanhGaussianSample {
  MatrixT<Scalar> mean, tanh_u, log_std, std, pre_tanh, action;  // [batch, action_dim]
  MatrixT<Scalar> log_prob;                                      // [batch, 1]
};

// actor_output [batch, 2*A] = [mu | u]; log_std = lo + (hi - lo)/2 * (tanh(u) + 1); x = mu + std * noise;
// action = tanh(x); log_prob = sum_d [-noise^2/2 - log_std - log(2 pi)/2 - 2 (ln 2 - x - softplus(-2x))].
template <typename Scalar>
void tanh_gaussian_sample(const MatrixT<Scalar>& actor_output, const MatrixT<Scalar>& noise,
                          Scalar log_std_min, Scalar log_std_max, TanhGaussianSample<Scalar>& out);

// Reparameterised backward: from dL/d(action) [batch, A] and dL/d(log_prob) [batch, 1] (noise fixed), returns
// dL/d(actor_output) [batch, 2A].
template <typename Scalar>
void tanh_gaussian_backward(const TanhGaussianSample<Scalar>& s, const MatrixT<Scalar>& noise,
                            const MatrixT<Scalar>& grad_action, const MatrixT<Scalar>& grad_log_prob,
                            Scalar log_std_min, Scalar log_std_max, MatrixT<Scalar>& grad_actor_output);

// Instantiated for float (the agent) and double (the tests' reference).

}  // namespace surf::rl
