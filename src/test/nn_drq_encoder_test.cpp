// The DrQ-v2 encoder + trunk: forward against a double reference (scaling /255 - 0.5, 4 convs + ReLU,
// Linear -> LayerNorm -> tanh), every parameter gradient of the composition against central differences, the
// full 9x84x84 shape, layouts, determinism, serialisation and errors.
#include <gtest/gtest.h>

#include <cmath>
#include <utility>
#include <vector>

#include "conv_reference.h"
#include "surf/nn/adam.h"
#include "surf/nn/conv2d.h"
#include "surf/nn/drq_encoder.h"
#include "surf/nn/loss.h"
#include "surf/nn/precision.h"
#include "surf/nn/serialize.h"
#include "surf/nn/trunk.h"

namespace surf::nn {
namespace {

using test::Vec;

// A small encoder with the DrQ-v2 structure: 3x19x17 -> 9x8 -> 7x6 -> 5x4 -> 3x2. With filters a multiple of
// oneDNN's channel block (8 on AVX2: nChw8c; 16 on AVX-512: nChw16c) the blocked layers chain natively;
// otherwise the blocks would be padded, so NCHW in between.
DrqEncoderSpec small_spec(int filters = 4) {
  DrqEncoderSpec s;
  s.channels = 3;
  s.height = 19;
  s.width = 17;
  s.filters = filters;
  return s;
}

std::vector<uint8_t> random_frames(int64_t bytes, Rng& rng) {
  std::vector<uint8_t> f(static_cast<size_t>(bytes));
  for (uint8_t& v : f) v = static_cast<uint8_t>(rng.integer(0, 255));
  return f;
}

// The double reference of encoder + trunk; params in the order encoder.parameters() then trunk.parameters().
struct Reference {
  DrqEncoderSpec spec;
  int features = 0;
  std::vector<Vec> params;
  Reference(const DrqEncoder& enc, const Trunk& trunk) : spec(enc.spec()), features(trunk.feature_dim()) {
    for (const Parameter* p : enc.parameters()) params.push_back(test::to_vec(p->value()));
    for (const Parameter* p : trunk.parameters()) params.push_back(test::to_vec(p->value()));
  }
  Vec encode(const std::vector<uint8_t>& frames, int64_t batch) const {
    Vec h(frames.size());
    for (size_t i = 0; i < frames.size(); ++i) h[i] = frames[i] / 255.0 - 0.5;
    for (int l = 0; l < spec.layers; ++l) h = test::conv_reference(spec.conv(l), batch, h, params[2 * l], params[2 * l + 1]);
    return h;
  }
  Vec forward(const std::vector<uint8_t>& frames, int64_t batch) const {
    const Vec h = encode(frames, batch);
    const size_t base = 2 * spec.layers;
    const Vec &w = params[base], &b = params[base + 1], &gain = params[base + 2], &bias = params[base + 3];
    const int64_t in = spec.output_dim();
    Vec out(static_cast<size_t>(batch * features));
    for (int64_t n = 0; n < batch; ++n) {
      Vec z(features);
      for (int f = 0; f < features; ++f) {
        double acc = b[f];
        for (int64_t k = 0; k < in; ++k) acc += w[f * in + k] * h[n * in + k];
        z[f] = acc;
      }
      double mean = 0, var = 0;
      for (double v : z) mean += v;
      mean /= features;
      for (double v : z) var += (v - mean) * (v - mean);
      var /= features;
      for (int f = 0; f < features; ++f)
        out[n * features + f] = std::tanh((z[f] - mean) / std::sqrt(var + 1e-5) * gain[f] + bias[f]);
    }
    return out;
  }
};

void randomise_biases(DrqEncoder& enc, Rng& rng) {
  auto params = enc.parameters();
  for (size_t i = 1; i < params.size(); i += 2) {
    Matrix& b = params[i]->mutable_value();
    for (int64_t j = 0; j < b.size(); ++j) b.data()[j] = static_cast<float>(rng.normal(0.0, 0.1));
  }
}

TEST(DrqEncoderTest, SpecMatchesDrqV2) {
  const DrqEncoderSpec s;  // defaults are DrQ-v2's
  EXPECT_EQ(s.output_dim(), 32 * 35 * 35);
  EXPECT_EQ(s.num_parameters(), 30368);
  EXPECT_EQ(s.conv(0).out_height(), 41);
  EXPECT_EQ(s.conv(3).out_width(), 35);
  // Spec §10: 4.36M + 14.02M + 12.62M + 11.29M multiply-adds per image.
  EXPECT_NEAR(s.macs_per_sample() / 1e6, 4.36 + 14.02 + 12.62 + 11.29, 0.02);
  DrqEncoderSpec bad = s;
  bad.height = 10;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
}

TEST(DrqEncoderTest, ForwardAndEveryGradientMatchTheReference) {
  const int block = blocked_channel_block();
  std::vector<int> filter_counts{4, 8};
  if (block > 8) filter_counts.push_back(block);  // a case that chains natively on this CPU as well
  for (int filters : filter_counts)
  for (ConvLayout layout : {ConvLayout::kPlain, ConvLayout::kBlocked})
  for (bool first_nhwc : {false, true}) {
    if (layout == ConvLayout::kPlain && first_nhwc) continue;  // the option applies to the blocked chain
    SCOPED_TRACE(to_string(layout) + " filters " + std::to_string(filters) + (first_nhwc ? " first conv NHWC" : ""));
    Rng rng(21);
    DrqEncoder enc(small_spec(filters), rng, Precision::kFp32, layout, first_nhwc);
    randomise_biases(enc, rng);
    Trunk trunk(static_cast<int>(enc.spec().output_dim()), 5, rng, Precision::kFp32);
    const int64_t batch = 2;
    const std::vector<uint8_t> frames = random_frames(batch * enc.spec().input_size(), rng);
    Matrix weights(batch, 5);
    for (int64_t i = 0; i < weights.size(); ++i) weights.data()[i] = static_cast<float>(rng.normal());

    enc.zero_grad();
    trunk.zero_grad();
    const Matrix& h = enc.forward(frames, batch);
    const Matrix out = trunk.forward(h);
    enc.backward(trunk.backward(weights));

    EXPECT_EQ(enc.chains_natively(), layout == ConvLayout::kBlocked && filters % block == 0) << "block " << block;
    Reference ref(enc, trunk);
    EXPECT_LT(test::relative_error(test::to_vec(out), ref.forward(frames, batch)), 1e-5);
    std::vector<const Parameter*> params = std::as_const(enc).parameters();
    for (const Parameter* p : trunk.parameters()) params.push_back(p);
    const Vec wd = test::to_vec(weights);
    auto loss = [&] { return test::dot(ref.forward(frames, batch), wd); };
    // Wider than 8 filters (AVX-512's block): every 8th element, or the check alone would take ~20 s.
    const size_t stride = filters > 8 ? 8 : 1;
    for (size_t i = 0; i < params.size(); ++i) {
      const Vec analytic = test::to_vec(params[i]->grad());
      Vec picked, numeric;
      Vec& v = ref.params[i];
      for (size_t j = 0; j < v.size(); j += stride) {
        const double saved = v[j];
        v[j] = saved + 1e-6;
        const double up = loss();
        v[j] = saved - 1e-6;
        const double down = loss();
        v[j] = saved;
        numeric.push_back((up - down) / 2e-6);
        picked.push_back(analytic[j]);
      }
      // fp32 through 4 convs, a Linear and a LayerNorm, against a double reference.
      EXPECT_LT(test::relative_error(picked, numeric), 2e-4)
          << "parameter " << i << " (" << params[i]->name() << ")";
    }
  }
}

TEST(DrqEncoderTest, FullSizeShapesForwardAndBackward) {
  Rng rng(5);
  DrqEncoder enc(DrqEncoderSpec{}, rng, Precision::kFp32);
  Trunk trunk(39200, 50, rng, Precision::kFp32);
  const int64_t batch = 2;
  std::vector<uint8_t> frames = random_frames(batch * 9 * 84 * 84, rng);
  frames[0] = 0;
  frames[1] = 255;
  const Matrix& h = enc.forward(frames, batch);
  EXPECT_TRUE(enc.chains_natively());  // 32 channels: the blocked layers hand over without reorders
  ASSERT_EQ(h.rows(), batch);
  ASSERT_EQ(h.cols(), 39200);
  EXPECT_GE(h.minCoeff(), 0.0f);  // after a ReLU
  Reference ref(enc, trunk);
  EXPECT_LT(test::relative_error(test::to_vec(h), ref.encode(frames, batch)), 1e-5);
  const Matrix& out = trunk.forward(h);
  ASSERT_EQ(out.cols(), 50);
  EXPECT_LT(out.cwiseAbs().maxCoeff(), 1.0f);
  EXPECT_LT(test::relative_error(test::to_vec(out), ref.forward(frames, batch)), 1e-4);
  enc.zero_grad();
  trunk.zero_grad();
  enc.backward(trunk.backward(Matrix::Ones(batch, 50)));
  for (const Parameter* p : enc.parameters()) {
    EXPECT_TRUE(p->grad().allFinite()) << p->name();
    EXPECT_GT(p->grad().cwiseAbs().maxCoeff(), 0.0f) << p->name();
  }
}

// bf16 chaining (activations pass between the convs as bf16 in oneDNN's blocked layout) against the same
// convs run one by one through the Matrix path (fp32 NCHW between them, each layer rounding its input to
// bf16): the same numbers, forward and every gradient, at the DrQ-v2 size and where the filters do not fill
// a block (then the encoder falls back to that Matrix path itself).
TEST(DrqEncoderTest, Bf16ChainMatchesTheLayerByLayerPath) {
  if (!cpu_supports_bf16()) GTEST_SKIP() << "no AVX512-BF16 on this CPU";
  for (const bool full : {true, false}) {
    DrqEncoderSpec spec = full ? DrqEncoderSpec{} : small_spec(4);
    SCOPED_TRACE(spec.describe());
    Rng rng(31), twin(31), data(4);
    DrqEncoder enc(spec, rng, Precision::kBf16);
    std::vector<Conv2d> convs;
    for (int l = 0; l < spec.layers; ++l) convs.emplace_back(spec.conv(l), twin, std::sqrt(2.0), Precision::kBf16);
    randomise_biases(enc, rng);
    auto params = enc.parameters();
    for (int l = 0; l < spec.layers; ++l) {
      convs[l].parameters()[0]->mutable_value() = params[2 * l]->value();
      convs[l].parameters()[1]->mutable_value() = params[2 * l + 1]->value();
    }
    const int64_t batch = 3;
    const std::vector<uint8_t> frames = random_frames(batch * spec.input_size(), data);
    Matrix grad(batch, spec.output_dim());
    for (int64_t i = 0; i < grad.size(); ++i) grad.data()[i] = static_cast<float>(data.normal());

    enc.zero_grad();
    const Matrix out = enc.forward(frames, batch);
    enc.backward(grad);
    EXPECT_EQ(enc.chains_natively(), full) << "32 filters fill whole blocks; 4 do not";

    Matrix h(batch, spec.input_size());
    for (int64_t i = 0; i < h.size(); ++i) h.data()[i] = static_cast<float>(frames[i]) * (1.0f / 255.0f) - 0.5f;
    std::vector<Matrix> inputs{h};
    for (Conv2d& c : convs) inputs.push_back(c.forward(inputs.back()));
    const Matrix* g = &grad;
    for (int l = spec.layers - 1; l >= 0; --l) g = &convs[l].backward(*g, l > 0);

    EXPECT_EQ(out, inputs.back()) << "the features";
    for (int l = 0; l < spec.layers; ++l) {
      EXPECT_EQ(params[2 * l]->grad(), convs[l].parameters()[0]->grad()) << "conv" << l << ".weight gradient";
      EXPECT_EQ(params[2 * l + 1]->grad(), convs[l].parameters()[1]->grad()) << "conv" << l << ".bias gradient";
    }
  }
}

TEST(DrqEncoderTest, SameSeedSameNetAndOutput) {
  Rng a(8), b(8), c(9), data(1);
  DrqEncoder e1(small_spec(), a), e2(small_spec(), b), e3(small_spec(), c);
  const std::vector<uint8_t> frames = random_frames(3 * small_spec().input_size(), data);
  const Matrix y1 = e1.forward(frames, 3), y2 = e2.forward(frames, 3), y3 = e3.forward(frames, 3);
  EXPECT_EQ(y1, y2);
  EXPECT_GT((y1 - y3).cwiseAbs().maxCoeff(), 0.0f);
}

TEST(DrqEncoderTest, SerialisationRoundTrip) {
  Rng a(1), b(2), data(3);
  DrqEncoder enc(small_spec(), a), loaded_enc(small_spec(), b);
  randomise_biases(enc, a);
  Trunk trunk(24, 5, a), loaded_trunk(24, 5, b);
  trunk.parameters()[2]->mutable_value().setConstant(1.5f);  // a non-default LayerNorm gain
  BinaryWriter out;
  enc.write(out);
  trunk.write(out);
  BinaryReader in(out.payload(), "test");
  loaded_enc.read(in);
  loaded_trunk.read(in);
  EXPECT_TRUE(in.at_end());
  const std::vector<uint8_t> frames = random_frames(2 * small_spec().input_size(), data);
  const Matrix expected = trunk.forward(enc.forward(frames, 2));
  EXPECT_EQ(loaded_trunk.forward(loaded_enc.forward(frames, 2)), expected);
  Matrix predicted;
  trunk.predict(enc.forward(frames, 2), predicted);
  EXPECT_LT((predicted - expected).cwiseAbs().maxCoeff(), 1e-6f);

  DrqEncoderSpec other = small_spec();
  other.filters = 5;
  DrqEncoder wrong(other, b);
  BinaryReader again(out.payload(), "test");
  EXPECT_THROW(wrong.read(again), std::runtime_error);
}

TEST(DrqEncoderTest, TrunkCopyAndPolyak) {
  Rng a(1), b(2);
  Trunk online(24, 5, a), target(24, 5, b);
  target.polyak_from(online, 1.0f);
  for (size_t i = 0; i < 4; ++i) EXPECT_EQ(target.parameters()[i]->value(), online.parameters()[i]->value());
  Trunk copy(online);
  online.parameters()[0]->mutable_value().setZero();
  EXPECT_GT(copy.parameters()[0]->value().cwiseAbs().maxCoeff(), 0.0f);
}

// The parameters wire into the project's Adam: encoder + trunk fit a fixed target from fixed frames.
TEST(DrqEncoderTest, AdamOnEncoderAndTrunkReducesALoss) {
  Rng rng(4);
  DrqEncoder enc(small_spec(8), rng, Precision::kFp32, ConvLayout::kBlocked);
  Trunk trunk(static_cast<int>(enc.spec().output_dim()), 5, rng, Precision::kFp32);
  std::vector<Parameter*> params = enc.parameters();
  for (Parameter* p : trunk.parameters()) params.push_back(p);
  AdamConfig config;
  config.lr = 3e-3f;
  Adam adam(params, config);
  const int64_t batch = 8;
  const std::vector<uint8_t> frames = random_frames(batch * enc.spec().input_size(), rng);
  Matrix target(batch, 5);
  for (int64_t i = 0; i < target.size(); ++i) target.data()[i] = static_cast<float>(rng.uniform(-0.8, 0.8));
  double first = 0, last = 0;
  for (int step = 0; step < 150; ++step) {
    adam.zero_grad();
    Matrix grad;
    const double loss = mse_loss(trunk.forward(enc.forward(frames, batch)), target, &grad);
    enc.backward(trunk.backward(grad));
    adam.step();
    if (step == 0) first = loss;
    last = loss;
  }
  EXPECT_LT(last, 0.2 * first) << "first " << first << " last " << last;
  // The conv weights moved too, not only the trunk.
  Rng fresh(4);
  DrqEncoder initial(small_spec(8), fresh, Precision::kFp32, ConvLayout::kBlocked);
  EXPECT_GT((enc.parameters()[0]->value() - initial.parameters()[0]->value()).cwiseAbs().maxCoeff(), 1e-3f);
}

TEST(DrqEncoderTest, BadInputsAreClearErrors) {
  Rng rng(1);
  DrqEncoder enc(small_spec(), rng);
  EXPECT_THROW(enc.backward(Matrix::Zero(1, 24)), std::invalid_argument);
  const std::vector<uint8_t> frames(small_spec().input_size() * 2 - 1);
  EXPECT_THROW(enc.forward(frames, 2), std::invalid_argument);
  EXPECT_THROW(enc.forward(nullptr, 2), std::invalid_argument);
  const std::vector<uint8_t> good(small_spec().input_size() * 2);
  enc.forward(good, 2);
  EXPECT_THROW(enc.backward(Matrix::Zero(2, 23)), std::invalid_argument);
}

}  // namespace
}  // namespace surf::nn
