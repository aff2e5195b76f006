// QPA's crop loss on the pixel reward model (qpa.augmentation from pixels; docs/pixels.md): its gradients against
// central differences; one crop covering whole segments is the model's own Bradley-Terry loss; only the member
// trained moves by its gradient; training steps lower the crop loss and are deterministic by seed.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "pixel_reward_test_util.h"
#include "surf/common/rng.h"
#include "surf/reward/pixel_qpa_loss.h"

namespace surf::reward {
namespace {

using nn::Matrix;
using test::brightness_pairs;

QpaCropConfig crop_config(int length) {
  QpaCropConfig c;
  c.segment_length = c.window_steps = length;
  c.window_start = 0;
  c.crops = 3;
  return c;
}

TEST(PixelQpaLossTest, GradientsMatchCentralDifferences) {
  PixelRewardConfig c = test::small_pixel_reward_config();
  c.pass_pairs = 1;  // one pass per pair: the differences check the passes' scaling too
  PixelRewardModel model(c, 3);
  Rng rng(9);
  const int length = 18;  // crops of 3 .. 13 steps
  const PixelSegmentPairs pairs = brightness_pairs(c, 2, length, length, rng, /*noise=*/true);
  const std::vector<QpaCrop> crops = sample_qpa_crops(2, crop_config(length), rng);
  model.zero_grad();
  const PixelRewardStats stats = pixel_qpa_member_loss(model, 0, pairs, crops, 3);
  EXPECT_GT(stats.loss, 0.0);
  for (nn::Parameter* p : model.parameters(1)) EXPECT_EQ(p->grad().cwiseAbs().maxCoeff(), 0.0f) << p->name();
  const int checked = test::expect_member_gradients_match(
      model, 0, [&] { return pixel_qpa_member_loss(model, 0, pairs, crops, 3).loss; },
      // several steps, the closest counts: a bias moves every ReLU of its unit, so a step can cross a kink
      // (seen: 1e-3 off by 5 %, 3e-5 within 0.3 %); a wrong gradient disagrees at every step
      {1e-3f, 3e-4f, 1e-4f, 3e-5f}, 0.02);
  EXPECT_EQ(checked, 2 * 4 + 2 * 3);  // 4 convs and 3 Linears, weight and bias each
}

TEST(PixelQpaLossTest, PassesGiveTheOnePassLossAndGradients) {
  const PixelRewardConfig c = test::small_pixel_reward_config();
  Rng rng(17);
  const int length = 18;
  const PixelSegmentPairs pairs = brightness_pairs(c, 5, length, length, rng, /*noise=*/true);
  const std::vector<QpaCrop> crops = sample_qpa_crops(5, crop_config(length), rng);
  test::expect_passes_match_one_pass(c, 5, [&](PixelRewardModel& m) {
    return pixel_qpa_member_loss(m, 0, pairs, crops, 3).loss;
  });
}

TEST(PixelQpaLossTest, OneWholeSegmentCropIsTheModelsOwnLoss) {
  const PixelRewardConfig c = test::small_pixel_reward_config();
  PixelRewardModel a(c, 7), b(c, 7);
  Rng rng(9);
  const PixelSegmentPairs pairs = brightness_pairs(c, 3, 5, 5, rng, true);
  const std::vector<QpaCrop> whole(3, QpaCrop{5, 0, 0});
  a.zero_grad();
  b.zero_grad();
  const PixelRewardStats s = pixel_qpa_member_loss(a, 1, pairs, whole, 1);
  const PixelRewardStats t = b.member_loss(1, pairs);
  EXPECT_NEAR(s.loss, t.loss, 1e-9);
  EXPECT_EQ(s.accuracy, t.accuracy);
  const auto pa = a.parameters(1), pb = b.parameters(1);
  for (size_t i = 0; i < pa.size(); ++i)
    EXPECT_LE((pa[i]->grad() - pb[i]->grad()).cwiseAbs().maxCoeff(),
              1e-6f * (1.0f + pb[i]->grad().cwiseAbs().maxCoeff()))
        << pa[i]->name();
}

TEST(PixelQpaLossTest, TrainingStepsLowerTheCropLossAndAreDeterministic) {
  PixelRewardConfig c = test::small_pixel_reward_config();
  c.lr = 1e-3f;
  Rng data(21);
  const PixelSegmentPairs pairs = brightness_pairs(c, 12, 18, 18, data);
  const QpaCropConfig config = crop_config(18);
  PixelRewardModel a(c, 4), b(c, 4);
  Rng ra(8), rb(8);
  double first = 0.0, last = 0.0;  // mean crop loss of the first and the last 10 of 100 steps
  for (int i = 0; i < 100; ++i) {
    const double loss = pixel_qpa_train_step(a, pairs, config, ra).loss;
    pixel_qpa_train_step(b, pairs, config, rb);
    if (i < 10) first += loss / 10;
    if (i >= 90) last += loss / 10;
  }
  EXPECT_LT(last, 0.7 * first) << "first " << first << ", last " << last;
  for (int m = 0; m < c.members; ++m) {
    const auto pa = a.parameters(m), pb = b.parameters(m);
    for (size_t i = 0; i < pa.size(); ++i) EXPECT_TRUE(pa[i]->value() == pb[i]->value()) << pa[i]->name();
  }
}

TEST(PixelQpaLossTest, BadInputIsAnError) {
  const PixelRewardConfig c = test::small_pixel_reward_config();
  PixelRewardModel model(c, 1);
  Rng rng(2);
  PixelSegmentPairs pairs = brightness_pairs(c, 2, 18, 18, rng);
  const std::vector<QpaCrop> crops = sample_qpa_crops(2, crop_config(18), rng);
  EXPECT_THROW(pixel_qpa_member_loss(model, 0, pairs, crops, 2), std::invalid_argument);  // 6 crops, not 4
  EXPECT_THROW(pixel_qpa_member_loss(model, 0, pairs, {QpaCrop{10, 9, 0}, QpaCrop{5, 0, 0}}, 1),
               std::invalid_argument);  // past the segment's end
  QpaCropConfig other = crop_config(18);
  other.segment_length = 20;
  other.window_steps = 20;
  EXPECT_THROW(pixel_qpa_train_step(model, pairs, other, rng), std::invalid_argument);
  pairs.labels[0] = -1;
  EXPECT_THROW(pixel_qpa_member_loss(model, 0, pairs, crops, 3), std::invalid_argument);
}

}  // namespace
}  // namespace surf::reward
