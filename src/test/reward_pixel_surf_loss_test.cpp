// SURF-pixel's member loss (spec/pixels.md §6) on the pixel reward model: its gradients (labelled crops plus the
// lambda-weighted, confidence-masked unlabelled term) against central differences; with whole-segment masks and
// no unlabelled pairs it is the model's own Bradley-Terry loss; pseudo-labels count only the pairs at or above
// tau; the crops of a pixel segment lie inside it with the spec's lengths; and on synthetic brightness segments
// the pseudo-labelled pairs do not hurt (and here help) held-out accuracy with few labels.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <vector>

#include "surf/common/rng.h"
#include "pixel_reward_test_util.h"
#include "surf/reward/pixel_surf_loss.h"

namespace surf::reward {
namespace {

using nn::Matrix;

using test::brightness_pairs;

PixelRewardConfig small_config() { return test::small_pixel_reward_config(); }

CropConfig crop_config(int length, int label_steps, int crop) {
  CropConfig c;
  c.segment_length = length;
  c.base_length = label_steps;
  c.crop_range = crop;
  return c;
}

std::vector<Matrix> gradients(PixelRewardModel& model, int m) {
  std::vector<Matrix> out;
  for (nn::Parameter* p : model.parameters(m)) out.push_back(p->grad());
  return out;
}

// Random-pixel segments of 6 steps (H = 4, crops of 1) and a loss at tau 0.5, so every unlabelled pair is
// confident and the unlabelled term is in the gradient.
constexpr int kLength = 6, kLabelSteps = 4;

PixelSurfBatch noisy_batch(const PixelRewardConfig& c, int labelled, int unlabelled, Rng& rng) {
  PixelSurfBatch batch;
  batch.labelled = brightness_pairs(c, labelled, kLength, kLabelSteps, rng, /*noise=*/true);
  batch.unlabelled = brightness_pairs(c, unlabelled, kLength, kLabelSteps, rng, /*noise=*/true);
  batch.labelled_crops = sample_crop_masks(labelled, crop_config(kLength, kLabelSteps, 1), rng);
  batch.unlabelled_crops = sample_crop_masks(unlabelled, crop_config(kLength, kLabelSteps, 1), rng);
  return batch;
}

PixelSurfLossConfig all_confident_loss() {
  PixelSurfLossConfig config;
  config.label_steps = kLabelSteps;
  config.tau = 0.5;
  config.lambda = 0.7;
  return config;
}

TEST(PixelSurfLossTest, GradientsMatchCentralDifferences) {
  PixelRewardConfig c = small_config();
  c.pass_pairs = 2;  // labelled 2, unlabelled 2 + 1: the differences check the passes' scaling too
  PixelRewardModel model(c, 3);
  Rng rng(5);
  const PixelSurfBatch batch = noisy_batch(c, 2, 3, rng);
  const PixelSurfLossConfig config = all_confident_loss();
  model.zero_grad();
  const PixelSurfLossStats stats = pixel_surf_member_loss(model, 0, batch, config);
  EXPECT_EQ(stats.confident, 3);
  EXPECT_GT(stats.unlabelled_loss, 0.0);
  EXPECT_NEAR(stats.loss, stats.labelled_loss + 0.7 * stats.unlabelled_loss, 1e-12);
  for (nn::Parameter* p : model.parameters(1)) EXPECT_EQ(p->grad().cwiseAbs().maxCoeff(), 0.0f) << p->name();
  const int checked = test::expect_member_gradients_match(
      model, 0, [&] { return pixel_surf_member_loss(model, 0, batch, config).loss; });
  EXPECT_EQ(checked, 2 * 4 + 2 * 3);  // 4 convs and 3 Linears, weight and bias each
}

TEST(PixelSurfLossTest, PassesGiveTheOnePassLossAndGradients) {
  const PixelRewardConfig c = small_config();
  Rng rng(15);
  const PixelSurfBatch batch = noisy_batch(c, 3, 5, rng);
  const PixelSurfLossConfig config = all_confident_loss();
  int confident = -1;
  test::expect_passes_match_one_pass(c, 5, [&](PixelRewardModel& m) {
    const PixelSurfLossStats s = pixel_surf_member_loss(m, 0, batch, config);
    if (confident >= 0) {
      EXPECT_EQ(s.confident, confident);
    }
    confident = s.confident;
    EXPECT_EQ(s.unlabelled, 5);
    return s.loss;
  });
}

TEST(PixelSurfLossTest, WholeSegmentsWithoutUnlabelledPairsAreTheModelsOwnLoss) {
  const PixelRewardConfig c = small_config();
  PixelRewardModel a(c, 7), b(c, 7);
  Rng rng(9);
  PixelSurfBatch batch;
  batch.labelled = brightness_pairs(c, 3, 5, 5, rng, true);
  batch.unlabelled = brightness_pairs(c, 0, 5, 5, rng);
  batch.labelled_crops = centre_masks(3, crop_config(5, 5, 0));
  batch.unlabelled_crops = centre_masks(0, crop_config(5, 5, 0));
  PixelSurfLossConfig config;
  config.label_steps = 5;
  a.zero_grad();
  b.zero_grad();
  const PixelSurfLossStats s = pixel_surf_member_loss(a, 1, batch, config);
  const PixelRewardStats t = b.member_loss(1, batch.labelled);
  EXPECT_NEAR(s.loss, t.loss, 1e-9);
  EXPECT_EQ(s.accuracy, t.accuracy);
  EXPECT_EQ(s.unlabelled, 0);
  const std::vector<Matrix> ga = gradients(a, 1), gb = gradients(b, 1);
  for (size_t i = 0; i < ga.size(); ++i)
    EXPECT_LE((ga[i] - gb[i]).cwiseAbs().maxCoeff(), 1e-6f * (1.0f + gb[i].cwiseAbs().maxCoeff())) << i;
}

TEST(PixelSurfLossTest, PseudoLabelsCountOnlyPairsAtOrAboveTau) {
  const PixelRewardConfig c = small_config();
  PixelRewardModel model(c, 11);
  Rng rng(13);
  const int length = 8, h = 4, n = 40;
  PixelSurfBatch batch;
  batch.labelled = brightness_pairs(c, 2, length, h, rng);
  batch.unlabelled = brightness_pairs(c, n, length, h, rng);
  batch.labelled_crops = centre_masks(2, crop_config(length, h, 2));
  batch.unlabelled_crops = sample_crop_masks(n, crop_config(length, h, 2), rng);
  // The confidences the loss must find: max softmax of the central-H sums of member 0's r̂.
  Matrix r0, r1;
  model.member_predict(0, batch.unlabelled.first_stacks.data(), batch.unlabelled.first_actions, r0);
  model.member_predict(0, batch.unlabelled.second_stacks.data(), batch.unlabelled.second_actions, r1);
  std::vector<double> p_max;
  for (int p = 0; p < n; ++p) {
    const double d = r1.middleRows(p * length + 2, h).cast<double>().sum() -
                     r0.middleRows(p * length + 2, h).cast<double>().sum();
    p_max.push_back(1.0 / (1.0 + std::exp(-std::abs(d))));
  }
  std::vector<double> sorted = p_max;
  std::sort(sorted.begin(), sorted.end());
  ASSERT_LT(sorted.front() + 1e-4, sorted.back()) << "the confidences must differ for the test to mean anything";
  PixelSurfLossConfig config;
  config.label_steps = h;
  config.lambda = 1.0;
  std::set<int> counts;
  for (int k : {0, n / 4, n / 2, 3 * n / 4, n - 1}) {
    // Halfway between two neighbours, so float rounding cannot move a pair across tau.
    config.tau = std::clamp(k == 0 ? 0.5 : 0.5 * (sorted[k - 1] + sorted[k]), 0.5, 1.0);
    const int expected = static_cast<int>(std::count_if(p_max.begin(), p_max.end(),
                                                        [&](double v) { return v >= config.tau; }));
    model.zero_grad();
    const PixelSurfLossStats s = pixel_surf_member_loss(model, 0, batch, config);
    EXPECT_EQ(s.confident, expected) << "tau " << config.tau;
    EXPECT_EQ(s.unlabelled, n);
    counts.insert(expected);
  }
  EXPECT_GE(counts.size(), 3u);
  // tau = 1: no pair is confident, the unlabelled term vanishes, its gradient too.
  config.tau = 1.0;
  model.zero_grad();
  const PixelSurfLossStats none = pixel_surf_member_loss(model, 0, batch, config);
  EXPECT_EQ(none.confident, 0);
  EXPECT_EQ(none.unlabelled_loss, 0.0);
  const std::vector<Matrix> with_pool = gradients(model, 0);
  PixelSurfBatch labelled_only = batch;
  labelled_only.unlabelled = brightness_pairs(c, 0, length, h, rng);
  labelled_only.unlabelled_crops = centre_masks(0, crop_config(length, h, 2));
  model.zero_grad();
  pixel_surf_member_loss(model, 0, labelled_only, config);
  const std::vector<Matrix> without = gradients(model, 0);
  for (size_t i = 0; i < with_pool.size(); ++i)
    EXPECT_LE((with_pool[i] - without[i]).cwiseAbs().maxCoeff(), 1e-6f * (1.0f + without[i].cwiseAbs().maxCoeff()));
}

TEST(PixelSurfLossTest, CropsOfAPixelSegmentLieInsideItWithTheSpecLengths) {
  // spec §6: L = H + 2w = 54 (walker, quadruped: w = c = 2) and 60 (cheetah: w = c = 5); lengths U{H-c .. H+c}.
  for (const int w : {2, 5}) {
    const CropConfig config = crop_config(50 + 2 * w, 50, w);
    Rng rng(17);
    std::set<int> lengths;
    std::set<int> starts;
    const CropMasks masks = sample_crop_masks(2000, config, rng);
    for (const Matrix* side : {&masks.first, &masks.second})
      for (int p = 0; p < side->rows(); ++p) {
        const auto row = side->row(p);
        int first = -1, last = -1, ones = 0;
        for (int i = 0; i < row.size(); ++i)
          if (row(i) != 0.0f) {
            EXPECT_EQ(row(i), 1.0f);
            if (first < 0) first = i;
            last = i;
            ++ones;
          }
        ASSERT_GE(first, 0);
        EXPECT_EQ(last - first + 1, ones) << "one contiguous window";
        EXPECT_GE(first, 0);
        EXPECT_LT(last, 50 + 2 * w);
        lengths.insert(ones);
        starts.insert(first);
        if (side == &masks.second) {  // the pair shares one length
          int other = 0;
          for (int i = 0; i < row.size(); ++i) other += masks.first(p, i) != 0.0f;
          EXPECT_EQ(other, ones);
        }
      }
    EXPECT_EQ(*lengths.begin(), 50 - w);
    EXPECT_EQ(*lengths.rbegin(), 50 + w);
    EXPECT_EQ(static_cast<int>(lengths.size()), 2 * w + 1);
    EXPECT_EQ(*starts.begin(), 0);
    EXPECT_EQ(*starts.rbegin(), 2 * w + w);  // L - (H - c)
  }
}

double accuracy(PixelRewardModel& model, const PixelSegmentPairs& pairs, int label_steps) {
  Matrix first, second;
  model.predict(pairs.first_stacks.data(), pairs.first_actions, first);
  model.predict(pairs.second_stacks.data(), pairs.second_actions, second);
  const int w = (pairs.length - label_steps) / 2;
  int correct = 0;
  for (int p = 0; p < pairs.pairs; ++p) {
    const double a = first.middleRows(p * pairs.length + w, label_steps).sum();
    const double b = second.middleRows(p * pairs.length + w, label_steps).sum();
    correct += (b > a ? 1 : 0) == pairs.labels[p];
  }
  return static_cast<double>(correct) / pairs.pairs;
}

// Few labels (8 pairs), many unlabelled ones: the same model, seed and labelled minibatches with and without the
// pseudo-labelled term (S's per-member order: zero all, that member's loss, one Adam step).
double train(bool ssl, int iterations, double& before, double& confident_share) {
  PixelRewardConfig c = small_config();
  c.lr = 1e-3f;  // the test's budget (S: 3e-5 over far more iterations)
  PixelRewardModel model(c, 21);
  Rng data(23), crops(29);
  const int length = 8, h = 4;
  const PixelSegmentPairs held_out = brightness_pairs(c, 96, length, h, data);
  const PixelSegmentPairs labelled = brightness_pairs(c, 8, length, h, data);
  const PixelSegmentPairs pool = brightness_pairs(c, 16, length, h, data);
  before = accuracy(model, held_out, h);
  PixelSurfLossConfig config;
  config.label_steps = h;
  config.tau = 0.9;
  config.lambda = 1.0;
  int64_t confident = 0, seen = 0;
  for (int it = 0; it < iterations; ++it)
    for (int m = 0; m < c.members; ++m) {
      PixelSurfBatch batch;
      batch.labelled = labelled;
      batch.labelled_crops = sample_crop_masks(labelled.pairs, crop_config(length, h, 2), crops);
      batch.unlabelled = ssl ? pool : brightness_pairs(c, 0, length, h, data);
      batch.unlabelled_crops = sample_crop_masks(batch.unlabelled.pairs, crop_config(length, h, 2), crops);
      model.zero_grad();
      const PixelSurfLossStats s = pixel_surf_member_loss(model, m, batch, config);
      model.adam_step();
      confident += s.confident;
      seen += s.unlabelled;
    }
  confident_share = seen > 0 ? static_cast<double>(confident) / seen : 0.0;
  return accuracy(model, held_out, h);
}

TEST(PixelSurfLossTest, PseudoLabelsDoNotHurtHeldOutAccuracyWithFewLabels) {
  double before = 0, share_ssl = 0, share_none = 0;
  const double supervised = train(false, 150, before, share_none);
  const double semi = train(true, 150, before, share_ssl);
  std::printf("[ learn    ] held-out accuracy %.3f before; after 150 iterations: %.3f with 8 labels, %.3f with 8 "
              "labels + 16 unlabelled pairs (%.0f %% confident on average)\n",
              before, supervised, semi, 100 * share_ssl);
  EXPECT_GT(share_ssl, 0.0);
  EXPECT_GE(semi, supervised - 0.03);
  EXPECT_GE(semi, before + 0.2);
  EXPECT_GE(semi, 0.75);
}

}  // namespace
}  // namespace surf::reward
