// Losses with their gradients (the gradient is what backward() of the net consumes).
#pragma once

#include "surf/nn/tensor.h"

namespace surf::nn {

// Mean squared error over all elements (PyTorch F.mse_loss, reduction mean). Writes dL/d(prediction) into
// `grad` (resized) when non-null. Throws on shape mismatch or non-finite input.
double mse_loss(const Matrix& prediction, const Matrix& target, Matrix* grad = nullptr);

// Throws std::invalid_argument naming `what` if any element is NaN or infinite.
void require_finite(const Matrix& value, const char* what);

}  // namespace surf::nn
