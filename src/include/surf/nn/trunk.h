// DrQ-v2's trunk: Linear(input -> feature_dim) -> LayerNorm -> tanh, between the pixel encoder and the
// actor / critic heads (each has its own; the target critic copies its trunk).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "surf/common/rng.h"
#include "surf/nn/layer_norm.h"
#include "surf/nn/mlp.h"
#include "surf/nn/precision.h"
#include "surf/nn/tensor.h"

namespace surf::nn {

class BinaryWriter;
class BinaryReader;

class Trunk {
 public:
  // Linear orthogonal (gain 1), zero bias; LayerNorm gain 1, bias 0, eps 1e-5 (DrQ-v2's weight_init).
  Trunk(int input_dim, int feature_dim, Rng& rng, Precision precision = Precision::kAuto);
  Trunk(const Trunk& other);  // deep copy (a target critic's trunk)
  Trunk& operator=(const Trunk&) = delete;

  int input_dim() const { return linear_.spec().input_dim; }
  int feature_dim() const { return linear_.spec().output_dim; }
  int64_t macs_per_sample() const { return linear_.spec().macs_per_sample(); }
  void set_max_threads(int threads) { linear_.set_max_threads(threads); }

  // features [batch, input_dim] -> [batch, feature_dim] in (-1, 1); valid until the next forward().
  const Matrix& forward(const Matrix& features);
  // Backward of the last forward(): accumulates parameter gradients; returns dL/d(features) when
  // want_input_grad (what the encoder's backward takes), otherwise an empty matrix.
  const Matrix& backward(const Matrix& grad_output, bool want_input_grad = true);
  // Inference; leaves the training cache alone.
  void predict(const Matrix& features, Matrix& output);

  void zero_grad();
  // linear weight [feature, input], linear bias, layer-norm gain, layer-norm bias.
  std::vector<Parameter*> parameters();
  std::vector<const Parameter*> parameters() const;
  void copy_from(const Trunk& other);
  void polyak_from(const Trunk& other, float tau);  // this <- tau other + (1 - tau) this

  void write(BinaryWriter& out) const;
  void read(BinaryReader& in);

 private:
  Mlp linear_;
  LayerNorm norm_;
  Matrix output_, grad_;
};

}  // namespace surf::nn
