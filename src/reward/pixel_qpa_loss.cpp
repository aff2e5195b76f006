#include "surf/reward/pixel_qpa_loss.h"

#include "surf/common/check.h"
#include "surf/reward/preference_loss.h"

namespace surf::reward {

using nn::Matrix;

PixelRewardStats pixel_qpa_member_loss(PixelRewardModel& model, int m, const PixelSegmentPairs& pairs,
                                       const std::vector<QpaCrop>& crops, int crops_per_pair) {
  const PixelRewardConfig& mc = model.config();
  const int64_t bytes = mc.encoder.input_size(), rows = static_cast<int64_t>(pairs.pairs) * pairs.length;
  require(pairs.pairs >= 1 && pairs.length >= 1, "pixel QPA loss: needs at least one pair of >= 1 step");
  require(static_cast<int64_t>(pairs.first_stacks.size()) == rows * bytes &&
              static_cast<int64_t>(pairs.second_stacks.size()) == rows * bytes &&
              pairs.first_actions.rows() == rows && pairs.second_actions.rows() == rows &&
              pairs.first_actions.cols() == mc.action_dim && pairs.second_actions.cols() == mc.action_dim &&
              static_cast<int>(pairs.labels.size()) == pairs.pairs,
          "pixel QPA loss: pairs of inconsistent sizes");
  for (int y : pairs.labels) require(y == 0 || y == 1, "pixel QPA loss: labels must be 0 or 1");
  require(crops_per_pair >= 1 && static_cast<int64_t>(crops.size()) == int64_t{pairs.pairs} * crops_per_pair,
          str("pixel QPA loss: ", crops.size(), " crops for ", pairs.pairs, " pairs of ", crops_per_pair));
  for (const QpaCrop& c : crops)
    require(c.length >= 1 && c.start_first >= 0 && c.start_second >= 0 && c.start_first + c.length <= pairs.length &&
                c.start_second + c.length <= pairs.length,
            str("pixel QPA loss: a crop of ", c.length, " steps outside segments of ", pairs.length));
  // In passes of pass_pairs pairs (PixelRewardModel::member_passes), each scaled by its share of the crop mean.
  PixelRewardStats stats;
  int correct = 0;
  model.member_passes(m, pairs, [&](int begin, int count, const PixelRewardModel::PassReturns& first,
                                    const PixelRewardModel::PassReturns& second, PixelRewardModel::PassGrads& g_first,
                                    PixelRewardModel::PassGrads& g_second) {
    const auto from = crops.begin() + int64_t{begin} * crops_per_pair;
    const std::vector<QpaCrop> mine(from, from + int64_t{count} * crops_per_pair);
    Eigen::VectorXd r0, r1;
    qpa_crop_returns(first, second, mine, crops_per_pair, r0, r1);
    std::vector<int> repeated(mine.size());
    for (size_t j = 0; j < mine.size(); ++j) repeated[j] = pairs.labels[begin + j / crops_per_pair];
    const PreferenceLoss loss = preference_loss(r0, r1, repeated);
    const double share = static_cast<double>(count) / pairs.pairs;  // steps no crop covers get no gradient
    qpa_crop_backward(loss.grad_first, loss.grad_second, mine, crops_per_pair, share, g_first, g_second);
    stats.loss += share * loss.loss;
    correct += loss.correct;
  });
  stats.accuracy = static_cast<double>(correct) / static_cast<double>(crops.size());
  return stats;
}

PixelRewardStats pixel_qpa_train_step(PixelRewardModel& model, const PixelSegmentPairs& pairs,
                                      const QpaCropConfig& config, Rng& rng) {
  config.validate();
  require(config.segment_length == pairs.length,
          str("pixel QPA step: crops for segments of ", config.segment_length, " steps, pairs of ", pairs.length));
  const int members = model.config().members;
  PixelRewardStats mean;
  for (int m = 0; m < members; ++m) {
    model.zero_grad();  // as PixelRewardModel::train_step: every member's gradients, then this member's step
    const std::vector<QpaCrop> crops = sample_qpa_crops(pairs.pairs, config, rng);
    const PixelRewardStats s = pixel_qpa_member_loss(model, m, pairs, crops, config.crops);
    model.adam_step();
    mean.loss += s.loss / members;
    mean.accuracy += s.accuracy / members;
  }
  return mean;
}

}  // namespace surf::reward
