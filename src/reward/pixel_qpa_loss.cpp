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
  // One forward over [first segments, second segments]: rows p * length + i, so [pairs, length] row-major views.
  std::vector<std::uint8_t> stacks(pairs.first_stacks);
  stacks.insert(stacks.end(), pairs.second_stacks.begin(), pairs.second_stacks.end());
  Matrix actions(2 * rows, mc.action_dim);
  actions.topRows(rows) = pairs.first_actions;
  actions.bottomRows(rows) = pairs.second_actions;
  const Matrix& r = model.member_forward(m, stacks.data(), actions);
  const Eigen::Map<const Matrix> first(r.data(), pairs.pairs, pairs.length),
      second(r.data() + rows, pairs.pairs, pairs.length);
  Eigen::VectorXd r0, r1;
  qpa_crop_returns(first, second, crops, crops_per_pair, r0, r1);
  std::vector<int> repeated(crops.size());
  for (size_t j = 0; j < crops.size(); ++j) repeated[j] = pairs.labels[j / crops_per_pair];
  const PreferenceLoss loss = preference_loss(r0, r1, repeated);
  Matrix grad = Matrix::Zero(2 * rows, 1);  // steps no crop covers get none
  Eigen::Map<Matrix> grad_first(grad.data(), pairs.pairs, pairs.length),
      grad_second(grad.data() + rows, pairs.pairs, pairs.length);
  qpa_crop_backward(loss.grad_first, loss.grad_second, crops, crops_per_pair, 1.0, grad_first, grad_second);
  model.member_backward(m, grad);
  PixelRewardStats stats;
  stats.loss = loss.loss;
  stats.accuracy = static_cast<double>(loss.correct) / static_cast<double>(crops.size());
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
