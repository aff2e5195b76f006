#include "surf/reward/preference_loss.h"

#include <cmath>

#include "surf/common/check.h"

namespace surf::reward {

namespace {
// log softmax of two logits, stable.
void log_softmax2(double a, double b, double& la, double& lb) {
  const double m = std::max(a, b);
  const double lse = m + std::log(std::exp(a - m) + std::exp(b - m));
  la = a - lse;
  lb = b - lse;
}
}  // namespace

Eigen::VectorXd second_preferred_probability(const Eigen::VectorXd& returns_first,
                                             const Eigen::VectorXd& returns_second) {
  require(returns_first.size() == returns_second.size(), "preference probability: size mismatch");
  Eigen::VectorXd p(returns_first.size());
  for (int64_t i = 0; i < p.size(); ++i) {
    double la, lb;
    log_softmax2(returns_first(i), returns_second(i), la, lb);
    p(i) = std::exp(lb);
  }
  return p;
}

PreferenceLoss preference_loss(const Eigen::VectorXd& returns_first, const Eigen::VectorXd& returns_second,
                               const std::vector<int>& labels, double label_margin, const Eigen::VectorXf* weights) {
  const int64_t n = returns_first.size();
  require(returns_second.size() == n && static_cast<int64_t>(labels.size()) == n,
          str("preference loss: ", returns_first.size(), " / ", returns_second.size(), " returns and ",
              labels.size(), " labels"));
  require(!weights || weights->size() == n, "preference loss: weights size mismatch");
  require(label_margin >= 0.0 && label_margin < 0.5, str("preference loss: label_margin must be in [0, 0.5), got ",
                                                        label_margin));
  require(returns_first.allFinite() && returns_second.allFinite(), "preference loss: returns contain NaN / inf");
  PreferenceLoss out;
  out.grad_first = Eigen::VectorXd::Zero(n);
  out.grad_second = Eigen::VectorXd::Zero(n);
  if (n == 0) return out;
  for (int64_t i = 0; i < n; ++i) {
    const int y = labels[i];
    require(y == 0 || y == 1 || y == -1, str("preference loss: label must be 0, 1 or -1, got ", y));
    double t0, t1;
    if (y == -1) {
      t0 = t1 = 0.5;
    } else {
      t1 = (y == 1 ? 1.0 - 2.0 * label_margin : 0.0) + label_margin;
      t0 = 1.0 - t1;
    }
    double l0, l1;
    log_softmax2(returns_first(i), returns_second(i), l0, l1);
    const double w = weights ? double((*weights)(i)) : 1.0;
    out.loss -= w * (t0 * l0 + t1 * l1);
    out.grad_first(i) = w * (std::exp(l0) - t0) / double(n);
    out.grad_second(i) = w * (std::exp(l1) - t1) / double(n);
    const int predicted = returns_second(i) > returns_first(i) ? 1 : 0;
    out.correct += predicted == (y == 1 ? 1 : 0);
  }
  out.loss /= double(n);
  return out;
}

}  // namespace surf::reward
