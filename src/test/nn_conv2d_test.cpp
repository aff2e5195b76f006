// Conv2d: forward against a naive double loop, every backward (data, weights, bias) against central
// differences of that reference, both layouts, accumulation, bf16 primitives, serialisation, bad shapes.
#include <gtest/gtest.h>

#include "conv_reference.h"
#include "nn/conv_primitives.h"
#include "surf/nn/conv2d.h"
#include "surf/nn/serialize.h"

namespace surf::nn {
namespace {

using test::Vec;

Matrix random_matrix(int64_t rows, int64_t cols, Rng& rng, double scale = 1.0) {
  Matrix m(rows, cols);
  for (int64_t i = 0; i < m.size(); ++i) m.data()[i] = static_cast<float>(rng.normal(0.0, scale));
  return m;
}

Conv2dSpec small_spec(int stride, bool relu) {
  Conv2dSpec s;
  s.in_channels = 3;
  s.out_channels = 5;
  s.height = 9;
  s.width = 8;  // not square: catches a swapped axis
  s.kernel = 3;
  s.stride = stride;
  s.relu = relu;
  return s;
}

// Bias values away from zero so a ReLU kink is unlikely to sit within the finite-difference step.
void randomise_bias(Conv2d& conv, Rng& rng) {
  Matrix& b = conv.parameters()[1]->mutable_value();
  for (int64_t i = 0; i < b.size(); ++i) b.data()[i] = static_cast<float>(rng.normal(0.0, 0.3));
}

TEST(Conv2dTest, ForwardMatchesNaiveLoopInBothLayouts) {
  for (ConvLayout layout : {ConvLayout::kPlain, ConvLayout::kBlocked, ConvLayout::kChannelsLast}) {
    for (int stride : {1, 2}) {
      for (bool relu : {false, true}) {
        SCOPED_TRACE(to_string(layout) + " stride " + std::to_string(stride) + (relu ? " relu" : ""));
        Rng rng(7);
        const Conv2dSpec spec = small_spec(stride, relu);
        Conv2d conv(spec, rng, std::sqrt(2.0), Precision::kFp32, layout);
        randomise_bias(conv, rng);
        const Matrix x = random_matrix(4, spec.input_size(), rng);
        const Matrix& y = conv.forward(x);
        ASSERT_EQ(y.rows(), 4);
        ASSERT_EQ(y.cols(), spec.output_size());
        const Vec expected = test::conv_reference(spec, 4, test::to_vec(x), test::to_vec(conv.parameters()[0]->value()),
                                                  test::to_vec(conv.parameters()[1]->value()));
        EXPECT_LT(test::relative_error(test::to_vec(y), expected), 1e-5);
      }
    }
  }
}

// Loss L = sum(output .* weights); every gradient against central differences of the double reference.
void check_gradients(ConvLayout layout, int stride, bool relu) {
  Rng rng(11);
  const Conv2dSpec spec = small_spec(stride, relu);
  Conv2d conv(spec, rng, 1.0, Precision::kFp32, layout);
  randomise_bias(conv, rng);
  const int64_t batch = 2;
  const Matrix x = random_matrix(batch, spec.input_size(), rng);
  const Matrix weights = random_matrix(batch, spec.output_size(), rng);
  conv.zero_grad();
  conv.forward(x);
  const Matrix grad_input = conv.backward(weights, true);

  Vec xd = test::to_vec(x), wd = test::to_vec(conv.parameters()[0]->value());
  Vec bd = test::to_vec(conv.parameters()[1]->value());
  const Vec gd = test::to_vec(weights);
  auto loss = [&] { return test::dot(test::conv_reference(spec, batch, xd, wd, bd), gd); };
  const double tol = 1e-4;
  EXPECT_LT(test::relative_error(test::to_vec(grad_input), test::numeric_gradient(loss, xd)), tol) << "data";
  EXPECT_LT(test::relative_error(test::to_vec(conv.parameters()[0]->grad()), test::numeric_gradient(loss, wd)), tol)
      << "weights";
  EXPECT_LT(test::relative_error(test::to_vec(conv.parameters()[1]->grad()), test::numeric_gradient(loss, bd)), tol)
      << "bias";
}

TEST(Conv2dTest, BackwardMatchesFiniteDifferences) {
  for (ConvLayout layout : {ConvLayout::kPlain, ConvLayout::kBlocked, ConvLayout::kChannelsLast}) {
    for (int stride : {1, 2}) {
      for (bool relu : {false, true}) {
        SCOPED_TRACE(to_string(layout) + " stride " + std::to_string(stride) + (relu ? " relu" : ""));
        check_gradients(layout, stride, relu);
      }
    }
  }
}

TEST(Conv2dTest, GradientsAccumulateAndInputGradIsOptional) {
  Rng rng(5);
  const Conv2dSpec spec = small_spec(2, true);
  Conv2d conv(spec, rng);
  const Matrix x = random_matrix(3, spec.input_size(), rng);
  const Matrix g = random_matrix(3, spec.output_size(), rng);
  conv.zero_grad();
  conv.forward(x);
  conv.backward(g, true);
  const Matrix once_w = conv.parameters()[0]->grad(), once_b = conv.parameters()[1]->grad();
  EXPECT_GT(once_w.cwiseAbs().maxCoeff(), 0.0f);
  const Matrix& none = conv.backward(g, false);
  EXPECT_EQ(none.size(), 0);
  EXPECT_LT((conv.parameters()[0]->grad() - 2 * once_w).cwiseAbs().maxCoeff(), 1e-4f * once_w.cwiseAbs().maxCoeff());
  EXPECT_LT((conv.parameters()[1]->grad() - 2 * once_b).cwiseAbs().maxCoeff(), 1e-4f * once_b.cwiseAbs().maxCoeff());
  conv.zero_grad();
  EXPECT_EQ(conv.parameters()[0]->grad().cwiseAbs().maxCoeff(), 0.0f);
}

TEST(Conv2dTest, LayoutsAgreeAndNewBatchSizesWork) {
  Rng a(3), b(3), data(4);
  const Conv2dSpec spec = small_spec(1, true);
  Rng c(3);
  Conv2d plain(spec, a, 1.0, Precision::kFp32, ConvLayout::kPlain);
  Conv2d blocked(spec, b, 1.0, Precision::kFp32, ConvLayout::kBlocked);
  Conv2d channels_last(spec, c, 1.0, Precision::kFp32, ConvLayout::kChannelsLast);
  for (int batch : {1, 6, 2}) {
    const Matrix x = random_matrix(batch, spec.input_size(), data);
    const Matrix g = random_matrix(batch, spec.output_size(), data);
    const Matrix y1 = plain.forward(x), y2 = blocked.forward(x), y3 = channels_last.forward(x);
    EXPECT_LT((y1 - y2).cwiseAbs().maxCoeff(), 1e-5f);
    EXPECT_LT((y1 - y3).cwiseAbs().maxCoeff(), 1e-5f);
    const Matrix d1 = plain.backward(g), d2 = blocked.backward(g), d3 = channels_last.backward(g);
    EXPECT_LT((d1 - d2).cwiseAbs().maxCoeff(), 1e-5f);
    EXPECT_LT((d1 - d3).cwiseAbs().maxCoeff(), 1e-5f);
  }
  EXPECT_LT((plain.parameters()[0]->grad() - blocked.parameters()[0]->grad()).cwiseAbs().maxCoeff(), 1e-4f);
}

TEST(Conv2dTest, OrthogonalInitWithGain) {
  Rng rng(1);
  Conv2dSpec spec = small_spec(1, false);
  Conv2d conv(spec, rng, std::sqrt(2.0));
  const Matrix& w = conv.parameters()[0]->value();  // [5, 27]: orthonormal rows times the gain
  const Matrix gram = w * w.transpose();
  EXPECT_LT((gram - 2.0f * Matrix::Identity(5, 5)).cwiseAbs().maxCoeff(), 1e-5f);
  EXPECT_EQ(conv.parameters()[1]->value().cwiseAbs().maxCoeff(), 0.0f);
}

// bf16 at the primitive level (the public layer refuses bf16 where the CPU lacks it, as Mlp does): where
// oneDNN has bf16 convolutions it must compute the same convolution to bf16 rounding; where it has none (AVX2
// machines) the failure must be a clear error.
TEST(Conv2dTest, Bf16PrimitivesMatchFp32Loosely) {
  detail::ConvShape shape;
  shape.batch = 2;
  shape.in_channels = 8;
  shape.out_channels = 16;
  shape.height = 11;
  shape.width = 11;
  shape.kernel = 3;
  shape.stride = 2;
  Rng rng(9);
  const Matrix x = random_matrix(2, 8 * 11 * 11, rng), w = random_matrix(16, 8 * 9, rng, 0.2);
  const Matrix bias = random_matrix(1, 16, rng), g = random_matrix(2, 16 * 5 * 5, rng);
  std::vector<uint16_t> x16(x.size()), w16(w.size()), g16(g.size());
  detail::to_bf16(x.data(), x16.data(), x.size());
  detail::to_bf16(w.data(), w16.data(), w.size());
  detail::to_bf16(g.data(), g16.data(), g.size());
  if (!cpu_supports_bf16()) {
    // oneDNN 2.6 has no bf16 convolution below AVX-512: the error must say so, not crash or emulate.
    EXPECT_FALSE(detail::bf16_convolution_supported());
    try {
      detail::ConvPrimitives b16(shape, detail::DType::kBf16, false, ConvLayout::kBlocked, true, 0);
      ADD_FAILURE() << "bf16 convolution built on a CPU without bf16 support";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("bf16"), std::string::npos) << e.what();
    }
    return;
  }
  EXPECT_TRUE(detail::bf16_convolution_supported());
  for (ConvLayout layout : {ConvLayout::kPlain, ConvLayout::kBlocked}) {
    SCOPED_TRACE(to_string(layout));
    detail::ConvPrimitives f32(shape, detail::DType::kF32, false, layout, true, 0);
    detail::ConvPrimitives b16(shape, detail::DType::kBf16, false, layout, true, 0);
    std::printf("bf16 %s kernels: %s (fp32: %s)\n", to_string(layout).c_str(), b16.kernels().c_str(),
                f32.kernels().c_str());
    Matrix y32(2, 16 * 25), y16(2, 16 * 25), dx32(2, 8 * 121), dx16(2, 8 * 121);
    Matrix dw32(16, 72), dw16(16, 72), db32(1, 16), db16(1, 16);
    f32.forward(x.data(), w.data(), bias.data(), y32.data());
    b16.forward(x16.data(), w16.data(), bias.data(), y16.data());
    f32.backward_data(g.data(), w.data(), dx32.data());
    b16.backward_data(g16.data(), w16.data(), dx16.data());
    f32.backward_weights(g.data(), dw32.data(), db32.data());
    b16.backward_weights(g16.data(), dw16.data(), db16.data());
    EXPECT_LT(test::relative_error(test::to_vec(y16), test::to_vec(y32)), 3e-2);
    EXPECT_LT(test::relative_error(test::to_vec(dx16), test::to_vec(dx32)), 3e-2);
    EXPECT_LT(test::relative_error(test::to_vec(dw16), test::to_vec(dw32)), 3e-2);
    EXPECT_LT(test::relative_error(test::to_vec(db16), test::to_vec(db32)), 3e-2);
  }
}

TEST(Conv2dTest, PublicBf16FollowsThePrecisionPolicy) {
  Rng rng(1);
  if (cpu_supports_bf16()) {
    Conv2d conv(small_spec(1, true), rng, 1.0, Precision::kBf16);
    EXPECT_EQ(conv.precision(), Precision::kBf16);
  } else {
    EXPECT_THROW(Conv2d(small_spec(1, true), rng, 1.0, Precision::kBf16), std::invalid_argument);
    EXPECT_EQ(Conv2d(small_spec(1, true), rng, 1.0, Precision::kAuto).precision(), Precision::kFp32);
  }
}

TEST(Conv2dTest, BadShapesAreClearErrors) {
  Rng rng(1);
  Conv2dSpec spec = small_spec(1, false);
  spec.height = 2;
  EXPECT_THROW(Conv2d(spec, rng), std::invalid_argument);
  spec = small_spec(1, false);
  spec.stride = 0;
  EXPECT_THROW(Conv2d(spec, rng), std::invalid_argument);
  Conv2d conv(small_spec(1, false), rng);
  EXPECT_THROW(conv.backward(Matrix::Zero(1, conv.spec().output_size())), std::invalid_argument);
  EXPECT_THROW(conv.forward(Matrix::Zero(2, conv.spec().input_size() + 1)), std::invalid_argument);
  conv.forward(Matrix::Zero(2, conv.spec().input_size()));
  EXPECT_THROW(conv.backward(Matrix::Zero(3, conv.spec().output_size())), std::invalid_argument);
  EXPECT_THROW(parse_conv_layout("nhwc"), std::invalid_argument);
  EXPECT_EQ(parse_conv_layout("channels_last"), ConvLayout::kChannelsLast);
}

TEST(Conv2dTest, SerialisationRoundTrip) {
  Rng a(1), b(2);
  Conv2d original(small_spec(2, true), a), other(small_spec(2, true), b);
  BinaryWriter out;
  original.write(out);
  BinaryReader in(out.payload(), "test");
  other.read(in);
  EXPECT_TRUE(in.at_end());
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(other.parameters()[i]->value(), original.parameters()[i]->value());
  }
  Conv2d different(small_spec(1, true), b);
  BinaryReader again(out.payload(), "test");
  EXPECT_THROW(different.read(again), std::runtime_error);
}

}  // namespace
}  // namespace surf::nn
