// Shared by the pixel reward-model tests (reward_pixel_reward_model_test, reward_pixel_surf_loss_test,
// loop_pixel_surf_test): a small model on 20x20 stacks of three 1-channel frames, and segment pairs of grey frames
// whose true reward is their brightness.
#pragma once

#include <cstdint>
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

}  // namespace surf::reward::test
