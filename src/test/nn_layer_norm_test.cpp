// LayerNorm: forward against a double reference (PyTorch semantics: biased variance, eps inside the sqrt),
// input / gain / bias gradients against central differences, accumulation, predict, serialisation, errors.
#include <gtest/gtest.h>

#include "conv_reference.h"
#include "surf/common/rng.h"
#include "surf/nn/layer_norm.h"
#include "surf/nn/serialize.h"

namespace surf::nn {
namespace {

using test::Vec;

Vec layer_norm_reference(int64_t rows, int dim, double eps, const Vec& x, const Vec& gain, const Vec& bias) {
  Vec y(x.size());
  for (int64_t r = 0; r < rows; ++r) {
    double mean = 0, var = 0;
    for (int c = 0; c < dim; ++c) mean += x[r * dim + c];
    mean /= dim;
    for (int c = 0; c < dim; ++c) var += (x[r * dim + c] - mean) * (x[r * dim + c] - mean);
    var /= dim;
    for (int c = 0; c < dim; ++c) y[r * dim + c] = (x[r * dim + c] - mean) / std::sqrt(var + eps) * gain[c] + bias[c];
  }
  return y;
}

Matrix random_matrix(int64_t rows, int64_t cols, Rng& rng, double mean = 0, double scale = 1) {
  Matrix m(rows, cols);
  for (int64_t i = 0; i < m.size(); ++i) m.data()[i] = static_cast<float>(rng.normal(mean, scale));
  return m;
}

TEST(LayerNormTest, ForwardMatchesReferenceAndNormalises) {
  Rng rng(1);
  LayerNorm norm(50);
  const Matrix x = random_matrix(6, 50, rng, 3.0, 2.0);
  const Matrix& y = norm.forward(x);
  // Default gain 1 / bias 0: each row has mean 0 and (biased) variance 1 - eps / (var + eps).
  for (int r = 0; r < 6; ++r) {
    EXPECT_NEAR(y.row(r).mean(), 0.0, 1e-5);
    EXPECT_NEAR(y.row(r).squaredNorm() / 50, 1.0, 1e-4);
  }
  Matrix& gain = norm.parameters()[0]->mutable_value();
  Matrix& bias = norm.parameters()[1]->mutable_value();
  gain = random_matrix(1, 50, rng);
  bias = random_matrix(1, 50, rng);
  const Matrix y2 = norm.forward(x);
  const Vec expected = layer_norm_reference(6, 50, 1e-5, test::to_vec(x), test::to_vec(gain), test::to_vec(bias));
  EXPECT_LT(test::relative_error(test::to_vec(y2), expected), 1e-5);
  Matrix predicted;
  norm.predict(x, predicted);
  EXPECT_LT((predicted - y2).cwiseAbs().maxCoeff(), 1e-6f);
}

TEST(LayerNormTest, BackwardMatchesFiniteDifferences) {
  Rng rng(2);
  const int dim = 7;
  const int64_t rows = 5;
  LayerNorm norm(dim);
  norm.parameters()[0]->mutable_value() = random_matrix(1, dim, rng, 1.0, 0.5);
  norm.parameters()[1]->mutable_value() = random_matrix(1, dim, rng);
  Matrix x = random_matrix(rows, dim, rng, 0.5, 1.5);
  x.row(2).setConstant(0.25f);  // a constant row: variance 0, only eps keeps it finite
  x(2, 3) = 0.2501f;
  const Matrix w = random_matrix(rows, dim, rng);
  norm.zero_grad();
  norm.forward(x);
  const Matrix dx = norm.backward(w);
  Vec xd = test::to_vec(x), gd = test::to_vec(norm.parameters()[0]->value()), bd = test::to_vec(norm.parameters()[1]->value());
  const Vec wd = test::to_vec(w);
  auto loss = [&] { return test::dot(layer_norm_reference(rows, dim, 1e-5, xd, gd, bd), wd); };
  // The near-constant row has a gradient of order 1/sqrt(eps): the reference's step must be small against it.
  EXPECT_LT(test::relative_error(test::to_vec(dx), test::numeric_gradient(loss, xd, 1e-8)), 1e-3) << "input";
  EXPECT_LT(test::relative_error(test::to_vec(norm.parameters()[0]->grad()), test::numeric_gradient(loss, gd)), 1e-5)
      << "gain";
  EXPECT_LT(test::relative_error(test::to_vec(norm.parameters()[1]->grad()), test::numeric_gradient(loss, bd)), 1e-5)
      << "bias";
  // Accumulation.
  const Matrix once = norm.parameters()[0]->grad();
  norm.backward(w);
  EXPECT_LT((norm.parameters()[0]->grad() - 2 * once).cwiseAbs().maxCoeff(), 1e-5f);
}

TEST(LayerNormTest, BackwardOfWellConditionedRowsIsTight) {
  Rng rng(3);
  const int dim = 50;
  LayerNorm norm(dim);
  norm.parameters()[0]->mutable_value() = random_matrix(1, dim, rng, 1.0, 0.3);
  const Matrix x = random_matrix(4, dim, rng, -1.0, 2.0), w = random_matrix(4, dim, rng);
  norm.zero_grad();
  norm.forward(x);
  const Matrix dx = norm.backward(w);
  Vec xd = test::to_vec(x), gd = test::to_vec(norm.parameters()[0]->value()), bd = test::to_vec(norm.parameters()[1]->value());
  auto loss = [&] { return test::dot(layer_norm_reference(4, dim, 1e-5, xd, gd, bd), test::to_vec(w)); };
  EXPECT_LT(test::relative_error(test::to_vec(dx), test::numeric_gradient(loss, xd)), 1e-4);
}

TEST(LayerNormTest, ErrorsAndSerialisation) {
  EXPECT_THROW(LayerNorm(0), std::invalid_argument);
  EXPECT_THROW(LayerNorm(4, 0.0f), std::invalid_argument);
  LayerNorm norm(4);
  EXPECT_THROW(norm.backward(Matrix::Zero(2, 4)), std::invalid_argument);
  EXPECT_THROW(norm.forward(Matrix::Zero(2, 5)), std::invalid_argument);
  norm.forward(Matrix::Ones(2, 4));
  EXPECT_THROW(norm.backward(Matrix::Zero(3, 4)), std::invalid_argument);

  Rng rng(4);
  norm.parameters()[0]->mutable_value() = random_matrix(1, 4, rng);
  norm.parameters()[1]->mutable_value() = random_matrix(1, 4, rng);
  BinaryWriter out;
  norm.write(out);
  LayerNorm loaded(4);
  BinaryReader in(out.payload(), "test");
  loaded.read(in);
  EXPECT_TRUE(in.at_end());
  EXPECT_EQ(loaded.parameters()[0]->value(), norm.parameters()[0]->value());
  EXPECT_EQ(loaded.parameters()[1]->value(), norm.parameters()[1]->value());
  LayerNorm wrong(5);
  BinaryReader again(out.payload(), "test");
  EXPECT_THROW(wrong.read(again), std::runtime_error);
}

}  // namespace
}  // namespace surf::nn
