// PPE's behaviour policy EXT (docs/ppe.md §3): the SAC actor's pre-tanh Gaussian N(mu_T, Sigma_T) with its mean
// moved by the KL-bounded step that most increases the coverage uncertainty M to first order,
//   mu_E = mu_T + sqrt(2 eps) Sigma_T g / sqrt(g^T Sigma_T g),  Sigma_E = Sigma_T,  g = dM/du at u = mu_T,
// so KL(N(mu_E, Sigma_T) || N(mu_T, Sigma_T)) = eps exactly. The step is taken in pre-tanh space, where SAC's
// Gaussian lives: tanh is a bijection, so this KL is also the KL between the squashed action distributions.
// The gradient comes through tanh: dM/du = dM/da * (1 - tanh^2 u). Rows with g ~ 0 are not moved.
#pragma once

#include <functional>
#include <vector>

#include "surf/common/rng.h"
#include "surf/nn/mlp.h"
#include "surf/rl/tanh_gaussian.h"

namespace surf::rl {

struct ProximalExplorationConfig {
  double epsilon = 0.01;  // KL budget (PPE Tab. 11)
  // sqrt(g^T Sigma g) at or below this leaves the row unshifted: its direction would be rounding noise.
  double min_gradient_scale = 1e-8;
  void validate() const;  // throws std::invalid_argument naming the field
};

// dM/du = dM/da * (1 - tanh^2(u)) elementwise, [n, A]: the chain rule through SAC's squashing.
template <typename Scalar>
MatrixT<Scalar> pre_tanh_gradient(const MatrixT<Scalar>& pre_tanh_mean, const MatrixT<Scalar>& action_gradient);

// mu_E for every row of mean / std / gradient [n, A] (Sigma_T = diag(std^2)). `shifted` (optional) gets one flag
// per row: false where g ~ 0 and the row was left as mu_T. Computed in double whatever Scalar is.
template <typename Scalar>
MatrixT<Scalar> proximal_mean(const MatrixT<Scalar>& mean, const MatrixT<Scalar>& std, const MatrixT<Scalar>& gradient,
                              const ProximalExplorationConfig& config, std::vector<bool>* shifted = nullptr);

// KL(N(mean_a, diag std^2) || N(mean_b, diag std^2)) = (1/2) sum_d ((mean_a - mean_b) / std)^2 of each row, [n].
template <typename Scalar>
Eigen::VectorXd same_covariance_kl(const MatrixT<Scalar>& mean_a, const MatrixT<Scalar>& mean_b,
                                   const MatrixT<Scalar>& std);

// dM/da at actions [n, A] in states obs [n, obs_dim] (e.g. the Morse network's action_gradient on obs‖action).
using ActionGradient = std::function<MatrixT<float>(const MatrixT<float>& obs, const MatrixT<float>& action)>;

struct BehaviourActions {
  MatrixT<float> action;        // a = tanh(mu_E + std * xi), clamped to [-1, 1] as Sac::act_batch
  MatrixT<float> target_mean;   // mu_T (pre-tanh)
  MatrixT<float> behaviour_mean;  // mu_E (pre-tanh)
  MatrixT<float> std;           // sigma_T = sigma_E
  std::vector<bool> shifted;    // per row
};

// The full EXT step for data collection: actor forward on obs [n, obs_dim] (inference path), mu_T and sigma_T by
// SAC's own formula (tanh_gaussian_sample), g = dM/da at tanh(mu_T) through `gradient`, the shift, one sample.
// log_std_min / max are the SacConfig's. Draws n * A normals from `rng`.
BehaviourActions proximal_actions(nn::Mlp& actor, const MatrixT<float>& obs, float log_std_min, float log_std_max,
                                  const ActionGradient& gradient, const ProximalExplorationConfig& config, Rng& rng);

}  // namespace surf::rl
