// Internal: the weight initialisation schemes.
#pragma once

#include "surf/common/rng.h"
#include "surf/nn/tensor.h"

namespace surf::nn::detail {

// PyTorch orthogonal_ (gain 1): QR of a Gaussian matrix (taller side first), column signs fixed by diag(R).
void init_orthogonal(Matrix& weight, Rng& rng);
// Every element U(-bound, bound).
void init_uniform(Matrix& value, double bound, Rng& rng);

}  // namespace surf::nn::detail
