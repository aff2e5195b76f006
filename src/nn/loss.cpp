#include "surf/nn/loss.h"

#include "surf/common/check.h"

namespace surf::nn {

void require_finite(const Matrix& value, const char* what) {
  require(value.allFinite(), str(what, " contains NaN or infinite values"));
}

double mse_loss(const Matrix& prediction, const Matrix& target, Matrix* grad) {
  require(prediction.rows() == target.rows() && prediction.cols() == target.cols(),
          str("mse_loss: prediction is ", prediction.rows(), "x", prediction.cols(), " but target is ",
              target.rows(), "x", target.cols()));
  require(prediction.size() > 0, "mse_loss: empty input");
  require_finite(prediction, "mse_loss prediction");
  require_finite(target, "mse_loss target");
  const double n = static_cast<double>(prediction.size());
  const double loss = (prediction - target).cast<double>().squaredNorm() / n;
  if (grad) *grad = (prediction - target) * static_cast<float>(2.0 / n);
  return loss;
}

}  // namespace surf::nn
