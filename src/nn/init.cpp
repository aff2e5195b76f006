// GCC 12 reports a false -Wmaybe-uninitialized inside Eigen's AVX-512 reductions used by the QR below.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

#include "init.h"

#include <Eigen/QR>

namespace surf::nn::detail {

void init_orthogonal(Matrix& w, Rng& rng) {
  const int64_t rows = w.rows(), cols = w.cols();
  const bool transpose = rows < cols;
  const int64_t tall = transpose ? cols : rows, wide = transpose ? rows : cols;
  Eigen::MatrixXd gaussian(tall, wide);
  for (int64_t i = 0; i < tall; ++i)
    for (int64_t j = 0; j < wide; ++j) gaussian(i, j) = rng.normal();
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(gaussian);
  Eigen::MatrixXd q = qr.householderQ() * Eigen::MatrixXd::Identity(tall, wide);
  for (int64_t j = 0; j < wide; ++j) {
    if (qr.matrixQR()(j, j) < 0) q.col(j) = -q.col(j);
  }
  if (transpose) {
    w = q.transpose().cast<float>();
  } else {
    w = q.cast<float>();
  }
}

void init_uniform(Matrix& m, double bound, Rng& rng) {
  for (int64_t i = 0; i < m.size(); ++i) m.data()[i] = static_cast<float>(rng.uniform(-bound, bound));
}

}  // namespace surf::nn::detail
