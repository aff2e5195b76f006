// Internal: the elementwise part of a layer's backward pass: dz = g * activation'(y), the bias gradient and the
// bf16 copy of dz, in one pass per row.
#pragma once

#include <cstdint>

#include "surf/nn/mlp.h"

namespace surf::nn::detail {

// Over the first `rows` rows of row-major [rows, cols] arrays: from the activation's output y (fp32 `y`, or
// the bf16 `y_bf16` when non-null), dz = g * activation'(y), the bias gradient accumulated into `bias_grad`
// when non-null, the bf16 copy of dz into `dz_bf16` when non-null.
void activation_backward(Activation activation, const float* y, const uint16_t* y_bf16, const float* g,
                         int64_t rows, int64_t cols, float* dz, float* bias_grad, uint16_t* dz_bf16);

}  // namespace surf::nn::detail
