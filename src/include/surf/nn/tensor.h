// The matrix type of the nn API and a trainable parameter (value + accumulated gradient).
#pragma once

#include <cstdint>
#include <string>

#include <Eigen/Core>

namespace surf::nn {

// Row-major float matrix: rows are samples, columns are features (matches PyTorch's [batch, features]).
using Matrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// One parameter tensor. A Linear weight is [out, in] (PyTorch layout), a bias is [1, out]. The value is only
// writable through mutable_value(), which bumps `version` so cached low-precision copies are refreshed.
class Parameter {
 public:
  Parameter() = default;
  Parameter(std::string name, int rows, int cols)
      : name_(std::move(name)), value_(Matrix::Zero(rows, cols)), grad_(Matrix::Zero(rows, cols)) {}

  const std::string& name() const { return name_; }
  const Matrix& value() const { return value_; }
  Matrix& mutable_value() {
    ++version_;
    return value_;
  }
  const Matrix& grad() const { return grad_; }
  Matrix& mutable_grad() { return grad_; }
  void zero_grad() { grad_.setZero(); }
  int64_t size() const { return value_.size(); }
  // Changes whenever the value may have changed (a counter, compared for equality only).
  uint64_t version() const { return version_; }

 private:
  std::string name_;
  Matrix value_;
  Matrix grad_;
  uint64_t version_ = 1;
};

}  // namespace surf::nn
