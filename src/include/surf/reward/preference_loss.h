// Bradley-Terry preference loss over summed segment rewards (spec §2): logits = [R(sigma^0), R(sigma^1)],
// P[sigma^1 > sigma^0] = softmax(logits)[1], cross-entropy against hard or soft targets.
#pragma once

#include <vector>

#include <Eigen/Core>

namespace surf::reward {

struct PreferenceLoss {
  double loss = 0.0;              // sum_i w_i * CE_i / n
  Eigen::VectorXd grad_first;     // dLoss / dR0_i
  Eigen::VectorXd grad_second;    // dLoss / dR1_i
  int correct = 0;                // argmax(logits) == label (ties -> 0; label -1 counts as 0, as the reference)
};

// P[sigma^1 > sigma^0] for each pair.
Eigen::VectorXd second_preferred_probability(const Eigen::VectorXd& returns_first,
                                             const Eigen::VectorXd& returns_second);

// Targets: y in {0, 1} -> one-hot * (1 - 2m) + m (m = label_margin; m = 0 is the hard CE of the reference);
// y = -1 ("equal") -> (0.5, 0.5). Optional per-pair weights w (e.g. a pseudo-label confidence mask); the
// denominator is always n, the whole batch (SURF: masked pairs count).
PreferenceLoss preference_loss(const Eigen::VectorXd& returns_first, const Eigen::VectorXd& returns_second,
                               const std::vector<int>& labels, double label_margin = 0.0,
                               const Eigen::VectorXf* weights = nullptr);

}  // namespace surf::reward
