#include "surf/nn/layer_norm.h"

#include <cmath>

#include "surf/common/check.h"
#include "surf/nn/serialize.h"

namespace surf::nn {

LayerNorm::LayerNorm(int dim, float eps)
    : dim_(dim), eps_(eps), gain_("layer_norm.gain", 1, dim > 0 ? dim : 1), bias_("layer_norm.bias", 1, dim > 0 ? dim : 1) {
  require(dim > 0, str("LayerNorm: dim must be > 0, got ", dim));
  require(eps > 0 && std::isfinite(eps), str("LayerNorm: eps must be positive, got ", eps));
  gain_.mutable_value().setOnes();
}

void LayerNorm::check(const Matrix& input, const char* what) const {
  require(input.rows() > 0, str("LayerNorm ", what, ": empty batch"));
  require(input.cols() == dim_,
          str("LayerNorm ", what, ": input has ", input.cols(), " columns, expected ", dim_));
}

namespace {

// Mean and 1/sqrt(biased variance + eps) of one row, accumulated in double (rows are short; this is exact
// enough that the fp32 gradient checks are not limited by it).
void row_stats(const float* x, int dim, float eps, float& mean, float& rstd) {
  double sum = 0;
  for (int c = 0; c < dim; ++c) sum += x[c];
  const double m = sum / dim;
  double var = 0;
  for (int c = 0; c < dim; ++c) var += (x[c] - m) * (x[c] - m);
  var /= dim;
  mean = static_cast<float>(m);
  rstd = static_cast<float>(1.0 / std::sqrt(var + eps));
}

}  // namespace

const Matrix& LayerNorm::forward(const Matrix& input) {
  check(input, "forward");
  const int64_t rows = input.rows();
  normalised_.resize(rows, dim_);
  output_.resize(rows, dim_);
  rstd_.resize(rows);
  const float* g = gain_.value().data();
  const float* b = bias_.value().data();
  for (int64_t r = 0; r < rows; ++r) {
    float mean, rstd;
    row_stats(input.row(r).data(), dim_, eps_, mean, rstd);
    rstd_[r] = rstd;
    const float* x = input.row(r).data();
    float* xh = normalised_.row(r).data();
    float* y = output_.row(r).data();
    for (int c = 0; c < dim_; ++c) {
      xh[c] = (x[c] - mean) * rstd;
      y[c] = xh[c] * g[c] + b[c];
    }
  }
  return output_;
}

const Matrix& LayerNorm::backward(const Matrix& grad_output) {
  require(normalised_.rows() > 0, "LayerNorm backward: no forward pass to differentiate");
  require(grad_output.rows() == normalised_.rows() && grad_output.cols() == dim_,
          str("LayerNorm backward: grad_output is ", grad_output.rows(), "x", grad_output.cols(), ", expected ",
              normalised_.rows(), "x", dim_));
  const int64_t rows = grad_output.rows();
  grad_input_.resize(rows, dim_);
  float* dg = gain_.mutable_grad().data();
  float* db = bias_.mutable_grad().data();
  const float* g = gain_.value().data();
  for (int64_t r = 0; r < rows; ++r) {
    const float* dy = grad_output.row(r).data();
    const float* xh = normalised_.row(r).data();
    float* dx = grad_input_.row(r).data();
    // dx = rstd * (dxh - mean(dxh) - xh * mean(dxh * xh)), with dxh = dy * gain.
    double sum_dxh = 0, sum_dxh_xh = 0;
    for (int c = 0; c < dim_; ++c) {
      const float dxh = dy[c] * g[c];
      sum_dxh += dxh;
      sum_dxh_xh += static_cast<double>(dxh) * xh[c];
      dg[c] += dy[c] * xh[c];
      db[c] += dy[c];
    }
    const float mean_dxh = static_cast<float>(sum_dxh / dim_);
    const float mean_dxh_xh = static_cast<float>(sum_dxh_xh / dim_);
    for (int c = 0; c < dim_; ++c) dx[c] = rstd_[r] * (dy[c] * g[c] - mean_dxh - xh[c] * mean_dxh_xh);
  }
  return grad_input_;
}

void LayerNorm::predict(const Matrix& input, Matrix& output) const {
  check(input, "predict");
  output.resize(input.rows(), dim_);
  const float* g = gain_.value().data();
  const float* b = bias_.value().data();
  for (int64_t r = 0; r < input.rows(); ++r) {
    float mean, rstd;
    row_stats(input.row(r).data(), dim_, eps_, mean, rstd);
    const float* x = input.row(r).data();
    float* y = output.row(r).data();
    for (int c = 0; c < dim_; ++c) y[c] = (x[c] - mean) * rstd * g[c] + b[c];
  }
}

void LayerNorm::zero_grad() {
  gain_.zero_grad();
  bias_.zero_grad();
}

std::vector<Parameter*> LayerNorm::parameters() { return {&gain_, &bias_}; }
std::vector<const Parameter*> LayerNorm::parameters() const { return {&gain_, &bias_}; }

void LayerNorm::copy_from(const LayerNorm& other) {
  require(other.dim_ == dim_, str("LayerNorm copy_from: dim ", other.dim_, " vs ", dim_));
  gain_.mutable_value() = other.gain_.value();
  bias_.mutable_value() = other.bias_.value();
}

void LayerNorm::write(BinaryWriter& out) const {
  out.text("net", "layer_norm");
  out.u32("dim", static_cast<uint32_t>(dim_));
  out.f32("eps", eps_);
  out.matrix("gain", gain_.value());
  out.matrix("bias", bias_.value());
}

void LayerNorm::read(BinaryReader& in) {
  if (in.text("net") != "layer_norm") throw std::runtime_error("checkpoint: expected a layer_norm");
  const uint32_t dim = in.u32("dim");
  const float eps = in.f32("eps");
  if (static_cast<int>(dim) != dim_ || eps != eps_) {
    throw std::runtime_error(
        str("checkpoint: layer_norm mismatch: file has dim ", dim, " eps ", eps, ", this one ", dim_, " ", eps_));
  }
  Matrix g, b;
  in.matrix("gain", g, 1, dim_);
  in.matrix("bias", b, 1, dim_);
  if (!g.allFinite() || !b.allFinite()) throw std::runtime_error("checkpoint: layer_norm holds NaN/inf");
  gain_.mutable_value() = std::move(g);
  bias_.mutable_value() = std::move(b);
}

}  // namespace surf::nn
