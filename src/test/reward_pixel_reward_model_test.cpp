// The pixel reward model (spec/pixels.md §5): its gradients through the head and every conv against central
// differences, each member's loss touching only that member, one Adam step per member per iteration, learning
// preferences between segments of synthetic frames whose true reward is their brightness, and a checkpoint
// that restores predictions and training exactly; the bf16 model (pixels.reward_precision) agrees with fp32 up
// to rounding, learns the same task and round-trips its checkpoint.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "surf/common/rng.h"
#include "pixel_reward_test_util.h"
#include "surf/reward/pixel_reward_model.h"

namespace surf::reward {
namespace {

using nn::Matrix;

PixelRewardConfig small_config() { return test::small_pixel_reward_config(); }

// Labels over the whole segment.
PixelSegmentPairs brightness_pairs(const PixelRewardConfig& c, int pairs, int length, Rng& rng) {
  return test::brightness_pairs(c, pairs, length, length, rng);
}

// Random frames, for the gradient check (every pixel differs, so every conv weight matters).
PixelSegmentPairs random_pairs(const PixelRewardConfig& c, int pairs, int length, Rng& rng) {
  PixelSegmentPairs out = brightness_pairs(c, pairs, length, rng);
  for (auto* stacks : {&out.first_stacks, &out.second_stacks})
    for (uint8_t& v : *stacks) v = static_cast<uint8_t>(rng.integer(0, 255));
  return out;
}

double accuracy(PixelRewardModel& model, const PixelSegmentPairs& pairs) {
  Matrix first, second;
  model.predict(pairs.first_stacks.data(), pairs.first_actions, first);
  model.predict(pairs.second_stacks.data(), pairs.second_actions, second);
  int correct = 0;
  for (int p = 0; p < pairs.pairs; ++p) {
    const double a = first.middleRows(p * pairs.length, pairs.length).sum();
    const double b = second.middleRows(p * pairs.length, pairs.length).sum();
    correct += (b > a ? 1 : 0) == pairs.labels[p];
  }
  return static_cast<double>(correct) / pairs.pairs;
}

TEST(PixelRewardModelTest, GradientsMatchCentralDifferences) {
  PixelRewardConfig c = small_config();
  c.pass_pairs = 2;  // passes of 2 + 1 pairs: the differences check the passes' scaling too
  PixelRewardModel model(c, 3);
  Rng rng(5);
  const PixelSegmentPairs pairs = random_pairs(c, 3, 4, rng);
  for (nn::Parameter* p : model.parameters(0)) p->zero_grad();
  for (nn::Parameter* p : model.parameters(1)) p->zero_grad();
  model.member_loss(0, pairs);
  for (nn::Parameter* p : model.parameters(1)) EXPECT_EQ(p->grad().cwiseAbs().maxCoeff(), 0.0f) << p->name();
  const int checked =
      test::expect_member_gradients_match(model, 0, [&] { return model.member_loss(0, pairs).loss; });
  EXPECT_EQ(checked, 2 * 4 + 2 * 3);  // 4 convs and 3 Linears, weight and bias each
}

TEST(PixelRewardModelTest, PassesGiveTheOnePassLossAndGradients) {
  Rng rng(13);
  const PixelSegmentPairs pairs = random_pairs(small_config(), 5, 4, rng);
  test::expect_passes_match_one_pass(small_config(), 5, [&](PixelRewardModel& m) {
    return m.member_loss(0, pairs).loss;
  });
}

TEST(PixelRewardModelTest, OneAdamStepPerMemberPerIteration) {
  PixelRewardModel model(small_config(), 3);
  Rng rng(7);
  const PixelSegmentPairs pairs = brightness_pairs(model.config(), 4, 3, rng);
  const std::vector<float> before(model.parameters(1).back()->value().data(),
                                  model.parameters(1).back()->value().data() + 1);
  model.train_step(pairs);
  EXPECT_EQ(model.adam_steps(), 2);
  EXPECT_NE(model.parameters(1).back()->value()(0, 0), before[0]);  // member 1 learnt too
}

// 400 iterations on fresh brightness pairs lift the held-out pair accuracy to >= 0.9.
void expect_learns_brightness(PixelRewardConfig c, const char* label) {
  c.lr = 1e-3f;  // the test's budget; S uses 3e-5 over far more iterations
  PixelRewardModel model(c, 11);
  Rng rng(13);
  const PixelSegmentPairs held_out = brightness_pairs(c, 64, 4, rng);
  const double before = accuracy(model, held_out);
  for (int it = 0; it < 400; ++it) model.train_step(brightness_pairs(c, 16, 4, rng));
  const double after = accuracy(model, held_out);
  std::printf("[ learn    ] %s: held-out pair accuracy %.3f before, %.3f after 400 iterations\n", label, before,
              after);
  EXPECT_GE(after, 0.9);
  EXPECT_GT(after, before + 0.2);
}

TEST(PixelRewardModelTest, LearnsPreferencesBetweenBrightnessSegments) {
  expect_learns_brightness(small_config(), "fp32");
}

TEST(PixelRewardModelTest, ReleasedWorkspacesChangeNeitherPredictionsNorTraining) {
  // The loop releases the model's activations after each session; the next forward must allocate them again.
  const PixelRewardConfig c = small_config();
  PixelRewardModel a(c, 25), b(c, 25);
  Rng rng(27);
  const PixelSegmentPairs pairs = brightness_pairs(c, 3, 4, rng);
  EXPECT_EQ(a.train_step(pairs).loss, b.train_step(pairs).loss);
  b.release_workspaces();
  EXPECT_EQ(a.train_step(pairs).loss, b.train_step(pairs).loss);
  b.release_workspaces();
  Matrix ra, rb;
  a.predict(pairs.first_stacks.data(), pairs.first_actions, ra);
  b.predict(pairs.first_stacks.data(), pairs.first_actions, rb);
  EXPECT_TRUE(ra == rb);
}

void expect_checkpoint_round_trip(const PixelRewardConfig& c) {
  PixelRewardModel a(c, 21);
  Rng rng(23);
  a.train_step(brightness_pairs(c, 4, 3, rng));
  const std::string path = testing::TempDir() + "pixel_reward_" + std::to_string(::getpid());
  a.save(path);
  PixelRewardModel b(c, 99);
  b.load(path);
  const PixelSegmentPairs next = brightness_pairs(c, 4, 3, rng);
  Matrix ra, rb;
  a.predict(next.first_stacks.data(), next.first_actions, ra);
  b.predict(next.first_stacks.data(), next.first_actions, rb);
  EXPECT_TRUE(ra == rb);
  EXPECT_EQ(a.train_step(next).loss, b.train_step(next).loss);
  a.predict(next.second_stacks.data(), next.second_actions, ra);
  b.predict(next.second_stacks.data(), next.second_actions, rb);
  EXPECT_TRUE(ra == rb);  // the Adam moments came back too
  PixelRewardConfig other = c;
  other.members = 3;
  PixelRewardModel wrong(other, 1);
  EXPECT_THROW(wrong.load(path), std::exception);
  std::remove(path.c_str());
}

TEST(PixelRewardModelTest, CheckpointRestoresPredictionsAndTraining) {
  expect_checkpoint_round_trip(small_config());
  if (!nn::cpu_supports_bf16()) return;
  PixelRewardConfig bf16 = small_config();
  bf16.encoder.filters = 16;  // the natively chained bf16 encoder
  bf16.precision = nn::Precision::kBf16;
  SCOPED_TRACE("bf16");
  expect_checkpoint_round_trip(bf16);
}

// pixels.reward_precision = bf16: from the same seed the same fp32 parameters; the loss and every gradient as
// fp32's up to bf16 rounding of the products' inputs (8 bits of mantissa). 16 filters fill the bf16 blocks, so the
// encoder chains its convs natively in bf16 (DrqEncoder), the path the runs take.
TEST(PixelRewardModelTest, Bf16AgreesWithFp32UpToRounding) {
  if (!nn::cpu_supports_bf16()) GTEST_SKIP() << "no AVX512-BF16 on this CPU";
  PixelRewardConfig c = small_config();
  c.encoder.filters = 16;
  PixelRewardConfig cb = c;
  cb.precision = nn::Precision::kBf16;
  PixelRewardModel fp32(c, 3), bf16(cb, 3);
  Rng rng(5);
  const PixelSegmentPairs pairs = random_pairs(c, 3, 4, rng);
  const auto pf = fp32.parameters(0), pb = bf16.parameters(0);
  ASSERT_EQ(pf.size(), pb.size());
  for (size_t i = 0; i < pf.size(); ++i) ASSERT_TRUE(pf[i]->value() == pb[i]->value()) << pf[i]->name();
  fp32.zero_grad();
  bf16.zero_grad();
  const double lf = fp32.member_loss(0, pairs).loss, lb = bf16.member_loss(0, pairs).loss;
  EXPECT_NEAR(lb, lf, 0.02 * std::abs(lf)) << "bf16 loss " << lb << ", fp32 " << lf;
  EXPECT_NE(lb, lf) << "bitwise the fp32 loss: the bf16 products were not taken";
  for (size_t i = 0; i < pf.size(); ++i) {
    const Matrix& gf = pf[i]->grad();
    const Matrix& gb = pb[i]->grad();
    const double cosine = gf.cwiseProduct(gb).sum() / (gf.norm() * gb.norm() + 1e-30);
    EXPECT_GT(cosine, 0.99) << pf[i]->name();
    EXPECT_NEAR(gb.norm(), gf.norm(), 0.05 * gf.norm()) << pf[i]->name();
  }
}

TEST(PixelRewardModelTest, Bf16LearnsPreferencesBetweenBrightnessSegments) {
  if (!nn::cpu_supports_bf16()) GTEST_SKIP() << "no AVX512-BF16 on this CPU";
  PixelRewardConfig c = small_config();
  c.encoder.filters = 16;
  c.precision = nn::Precision::kBf16;
  expect_learns_brightness(c, "bf16");
}

TEST(PixelRewardModelTest, RejectsBadInput) {
  PixelRewardConfig c = small_config();
  c.action_dim = 0;
  EXPECT_THROW(PixelRewardModel(c, 1), std::invalid_argument);
  c = small_config();
  c.precision = nn::Precision::kAuto;  // the caller says which
  EXPECT_THROW(PixelRewardModel(c, 1), std::invalid_argument);
  PixelRewardModel model(small_config(), 1);
  Rng rng(1);
  PixelSegmentPairs pairs = brightness_pairs(model.config(), 2, 3, rng);
  pairs.labels.pop_back();
  EXPECT_THROW(model.train_step(pairs), std::invalid_argument);
  EXPECT_THROW(model.member_loss(2, pairs), std::invalid_argument);
}

}  // namespace
}  // namespace surf::reward
