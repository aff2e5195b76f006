#include "activation_backward.h"

#include <algorithm>
#include <cstring>

#include "gemm.h"

namespace surf::nn::detail {

namespace {

// dz = g * activation'(y) over one row, as plain loops over restrict pointers so GCC vectorises them (Eigen
// 3.4 does not vectorise select(): the scalar LeakyReLU loop was 15 % of a SURF reward step). Each element is
// the same IEEE operation as before (a compare and a select, one multiply for the leaky slope), so results are
// bit-identical.
void activation_derivative_row(Activation activation, const float* __restrict y, const float* __restrict g,
                               float* __restrict dz, int64_t cols) {
  switch (activation) {
    case Activation::kIdentity:
      std::copy_n(g, cols, dz);
      break;
    case Activation::kRelu:
      for (int64_t c = 0; c < cols; ++c) dz[c] = y[c] > 0.0f ? g[c] : 0.0f;
      break;
    case Activation::kLeakyRelu: {
      // GCC will not if-convert a loop with a multiply on one branch (it may trap), so spell out the vectors:
      // both sides computed, then a lane select.
      using Vec8 = float __attribute__((vector_size(32)));
      int64_t c = 0;
      for (; c + 8 <= cols; c += 8) {
        Vec8 yv, gv;
        std::memcpy(&yv, y + c, sizeof(yv));
        std::memcpy(&gv, g + c, sizeof(gv));
        const Vec8 leak = 0.01f * gv;
        const Vec8 out = yv > 0.0f ? gv : leak;
        std::memcpy(dz + c, &out, sizeof(out));
      }
      for (; c < cols; ++c) dz[c] = y[c] > 0.0f ? g[c] : 0.01f * g[c];
      break;
    }
    case Activation::kTanh: {
      // Eigen's packet code, as before: a plain loop here would be contracted to FMAs by GCC (other bits).
      using Row = Eigen::Map<const Eigen::Array<float, 1, Eigen::Dynamic>>;
      Eigen::Map<Eigen::Array<float, 1, Eigen::Dynamic>>(dz, cols) = Row(g, cols) * (1.0f - Row(y, cols).square());
      break;
    }
  }
}

}  // namespace

// One pass per row (kept in L1): dz = g * activation'(y) from the activation's output y (fp32 `y`, or the
// bf16 `y_bf16` when non-null), the bias gradient accumulated from dz, and the bf16 copy of dz when `dz_bf16`
// is non-null.
void activation_backward(Activation activation, const float* y, const uint16_t* y_bf16, const float* g,
                         int64_t rows, int64_t cols, float* dz, float* bias_grad, uint16_t* dz_bf16) {
  Eigen::RowVectorXf y_row(y_bf16 ? cols : 0);
  for (int64_t r = 0; r < rows; ++r) {
    if (y_bf16) {
      const uint16_t* src = y_bf16 + r * cols;
      for (int64_t c = 0; c < cols; ++c) {
        const uint32_t bits = static_cast<uint32_t>(src[c]) << 16;
        std::memcpy(&y_row[c], &bits, sizeof(bits));
      }
    }
    const float* yr = y_bf16 ? y_row.data() : y + r * cols;
    float* dzr = dz + r * cols;
    activation_derivative_row(activation, yr, g + r * cols, dzr, cols);
    if (bias_grad) {
      for (int64_t c = 0; c < cols; ++c) bias_grad[c] += dzr[c];
    }
    if (dz_bf16) to_bf16(dzr, dz_bf16 + r * cols, cols);
  }
}

}  // namespace surf::nn::detail
