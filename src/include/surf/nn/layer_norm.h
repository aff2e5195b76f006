// Layer normalisation over the features of each row (PyTorch nn.LayerNorm on the last axis): y = (x - mean) /
// sqrt(var + eps) * gain + bias, with the biased variance, learnable gain (init 1) and bias (init 0).
#pragma once

#include <string>
#include <vector>

#include "surf/nn/tensor.h"

namespace surf::nn {

class BinaryWriter;
class BinaryReader;

class LayerNorm {
 public:
  explicit LayerNorm(int dim, float eps = 1e-5f);

  int dim() const { return dim_; }
  float eps() const { return eps_; }
  // input [batch, dim] -> output [batch, dim]; caches what backward() needs. Valid until the next forward().
  const Matrix& forward(const Matrix& input);
  // Backward of the last forward(): accumulates the gain / bias gradients, returns dL/d(input).
  const Matrix& backward(const Matrix& grad_output);
  // Inference forward; leaves the training cache alone.
  void predict(const Matrix& input, Matrix& output) const;

  void zero_grad();
  std::vector<Parameter*> parameters();  // gain [1, dim], bias [1, dim]
  std::vector<const Parameter*> parameters() const;
  void copy_from(const LayerNorm& other);

  void write(BinaryWriter& out) const;
  void read(BinaryReader& in);  // requires the same dim and eps

 private:
  void check(const Matrix& input, const char* what) const;
  int dim_;
  float eps_;
  Parameter gain_, bias_;
  Matrix normalised_;      // x-hat of the last forward
  Eigen::VectorXf rstd_;   // 1 / sqrt(var + eps) per row
  Matrix output_, grad_input_;
};

}  // namespace surf::nn
