// Shared by the pixel reward-model tests (reward_pixel_reward_model_test, reward_pixel_surf_loss_test,
// loop_pixel_surf_test): a small model on 20x20 stacks of three 1-channel frames, and segment pairs of grey frames
// whose true reward is their brightness.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <initializer_list>
#include <vector>

#include "surf/common/rng.h"
#include "surf/reward/pixel_reward_model.h"

namespace surf::reward::test {

// 2 members, 4 filters, a 16-16 head, 2 action dims: 20 -> 9 -> 7 -> 5 -> 3 through the encoder.
inline PixelRewardConfig small_pixel_reward_config() {
  PixelRewardConfig c;
  c.encoder.channels = 3;
  c.encoder.height = c.encoder.width = 20;
  c.encoder.filters = 4;
  c.action_dim = 2;
  c.members = 2;
  c.hidden = {16, 16};
  return c;
}

// `pairs` pairs of `length` steps. Each step's stack is uniform grey of a random brightness b (or random pixels
// with `noise`), with random actions; the label says which segment has the larger brightness sum over its central
// `label_steps` steps.
inline PixelSegmentPairs brightness_pairs(const PixelRewardConfig& c, int pairs, int length, int label_steps,
                                          Rng& rng, bool noise = false) {
  PixelSegmentPairs out;
  out.pairs = pairs;
  out.length = length;
  const int64_t bytes = c.encoder.input_size(), rows = static_cast<int64_t>(pairs) * length;
  const int w = (length - label_steps) / 2;
  out.first_stacks.resize(rows * bytes);
  out.second_stacks.resize(rows * bytes);
  out.first_actions = nn::Matrix::Zero(rows, c.action_dim);
  out.second_actions = nn::Matrix::Zero(rows, c.action_dim);
  for (int p = 0; p < pairs; ++p) {
    int64_t sums[2] = {0, 0};
    for (int s = 0; s < 2; ++s) {
      auto& stacks = s == 0 ? out.first_stacks : out.second_stacks;
      nn::Matrix& actions = s == 0 ? out.first_actions : out.second_actions;
      for (int i = 0; i < length; ++i) {
        const int64_t row = static_cast<int64_t>(p) * length + i;
        const int b = static_cast<int>(rng.integer(0, 255));
        for (int64_t k = 0; k < bytes; ++k)
          stacks[row * bytes + k] = static_cast<uint8_t>(noise ? rng.integer(0, 255) : b);
        for (int a = 0; a < c.action_dim; ++a) actions(row, a) = static_cast<float>(rng.uniform(-1, 1));
        if (i >= w && i < w + label_steps) sums[s] += b;
      }
    }
    out.labels.push_back(sums[1] > sums[0] ? 1 : 0);
  }
  return out;
}

// Member m's gradients (already accumulated by one loss evaluation) against central differences of `loss` at the
// largest entry of each parameter: the step in `steps` closest to the analytic value counts, within `relative`
// of the larger magnitude plus 2e-4. `loss` must re-evaluate the member's loss (its gradient accumulation is
// ignored: the gradients are copied first). Returns how many parameters were checked.
inline int expect_member_gradients_match(PixelRewardModel& model, int m, const std::function<double()>& loss,
                                         std::initializer_list<float> steps = {1e-3f}, double relative = 0.03) {
  std::vector<nn::Matrix> grads;
  for (nn::Parameter* p : model.parameters(m)) grads.push_back(p->grad());
  int checked = 0;
  for (nn::Parameter* p : model.parameters(m)) {
    const nn::Matrix& grad = grads[checked++];
    Eigen::Index r = 0, col = 0;
    const double analytic = grad.cwiseAbs().maxCoeff(&r, &col) > 0 ? grad(r, col) : 0.0f;
    double best = 1e300, numeric = 0.0;
    for (float eps : steps) {
      const float saved = p->value()(r, col);
      p->mutable_value()(r, col) = saved + eps;
      const double up = loss();
      p->mutable_value()(r, col) = saved - eps;
      const double down = loss();
      p->mutable_value()(r, col) = saved;
      const double n = (up - down) / (2 * eps);
      if (std::abs(n - analytic) < best) best = std::abs(n - analytic), numeric = n;
    }
    EXPECT_LE(best, relative * std::max(std::abs(numeric), std::abs(analytic)) + 2e-4)
        << p->name() << " [" << r << "," << col << "]: numeric " << numeric << ", analytic " << analytic;
  }
  return checked;
}

// `loss` (one member's loss, its gradients accumulated) on models of `config` with passes of 1 and 2 pairs
// against one pass over all `pairs` (PixelRewardModel::member_passes): the same loss and member-0 gradients to
// float rounding, since only the order of the sums differs.
inline void expect_passes_match_one_pass(PixelRewardConfig config, int pairs,
                                         const std::function<double(PixelRewardModel&)>& loss) {
  auto run = [&](int pass_pairs, std::vector<nn::Matrix>& grads) {
    config.pass_pairs = pass_pairs;
    PixelRewardModel model(config, 3);
    model.zero_grad();
    const double value = loss(model);
    grads.clear();
    for (nn::Parameter* p : model.parameters(0)) grads.push_back(p->grad());
    return value;
  };
  std::vector<nn::Matrix> one, passes;
  const double whole = run(pairs, one);
  for (int pass_pairs : {1, 2}) {
    const double value = run(pass_pairs, passes);
    EXPECT_NEAR(value, whole, 1e-6 * std::abs(whole) + 1e-9) << "passes of " << pass_pairs;
    ASSERT_EQ(passes.size(), one.size());
    for (size_t i = 0; i < one.size(); ++i) {
      const double scale = one[i].cwiseAbs().maxCoeff();
      EXPECT_GT(scale, 0.0) << "parameter " << i << " has no gradient";
      EXPECT_LE((passes[i] - one[i]).cwiseAbs().maxCoeff(), 1e-4 * scale + 1e-6)  // a bias sums terms of both signs
          << "passes of " << pass_pairs << ", parameter " << i;
    }
  }
}

}  // namespace surf::reward::test
