#include "surf/reward/pixel_surf_loss.h"

#include "surf/common/check.h"
#include "surf/reward/preference_loss.h"

namespace surf::reward {

using nn::Matrix;

namespace {

// Checks one side of the batch and returns its rows (pairs * length).
int64_t checked_rows(const PixelSegmentPairs& pairs, const CropMasks& crops, int64_t bytes, int action_dim,
                     bool need_labels, const char* what) {
  const int64_t rows = static_cast<int64_t>(pairs.pairs) * pairs.length;
  require(pairs.pairs >= 0 && pairs.length >= 1 && static_cast<int64_t>(pairs.first_stacks.size()) == rows * bytes &&
              static_cast<int64_t>(pairs.second_stacks.size()) == rows * bytes && pairs.first_actions.rows() == rows &&
              pairs.second_actions.rows() == rows && pairs.first_actions.cols() == action_dim &&
              pairs.second_actions.cols() == action_dim,
          str("pixel SURF loss: ", what, " pairs of inconsistent sizes"));
  require(!need_labels || static_cast<int>(pairs.labels.size()) == pairs.pairs,
          str("pixel SURF loss: ", what, " pairs need one label each"));
  require(crops.first.rows() == pairs.pairs && crops.second.rows() == pairs.pairs &&
              crops.first.cols() == pairs.length && crops.second.cols() == pairs.length,
          str("pixel SURF loss: ", what, " crop masks are not [pairs, length]"));
  return rows;
}

// Masked sums of one pass's rows: sums(p) = sum_i mask(begin + p, i) * r(p, i).
Eigen::VectorXd masked_sums(const PixelRewardModel::PassReturns& r, const Matrix& mask, int begin) {
  return r.cwiseProduct(mask.middleRows(begin, r.rows())).cast<double>().rowwise().sum();
}

// dLoss/dr̂ of one side of a pass: weight * dLoss/dR_p * mask(begin + p, i).
void scatter(const Eigen::VectorXd& grad_sums, double weight, const Matrix& mask, int begin,
             PixelRewardModel::PassGrads& grad) {
  for (int p = 0; p < grad.rows(); ++p)
    for (int i = 0; i < grad.cols(); ++i)
      grad(p, i) = static_cast<float>(weight * grad_sums(p) * mask(begin + p, i));
}

}  // namespace

void PixelSurfLossConfig::validate() const {
  require(label_steps >= 1, str("pixel SURF loss: label_steps must be >= 1, got ", label_steps));
  require(tau >= 0.5 && tau <= 1.0, str("pixel SURF loss: tau must lie in [0.5, 1], got ", tau));
  require(lambda >= 0.0, str("pixel SURF loss: lambda must be >= 0, got ", lambda));
}

PixelSurfLossStats pixel_surf_member_loss(PixelRewardModel& model, int m, const PixelSurfBatch& batch,
                                          const PixelSurfLossConfig& config) {
  config.validate();
  const PixelRewardConfig& mc = model.config();
  const int64_t bytes = mc.encoder.input_size();
  const PixelSegmentPairs &lab = batch.labelled, &unl = batch.unlabelled;
  require(lab.pairs >= 1, "pixel SURF loss: needs at least one labelled pair");
  checked_rows(lab, batch.labelled_crops, bytes, mc.action_dim, true, "labelled");
  for (int y : lab.labels) require(y == 0 || y == 1, "pixel SURF loss: labels must be 0 or 1");
  checked_rows(unl, batch.unlabelled_crops, bytes, mc.action_dim, false, "unlabelled");
  PixelSurfLossStats stats;
  int correct = 0;
  // In passes of pass_pairs pairs (PixelRewardModel::member_passes), each scaled by its share of its mean.
  model.member_passes(m, lab, [&](int begin, int count, const PixelRewardModel::PassReturns& first,
                                  const PixelRewardModel::PassReturns& second, PixelRewardModel::PassGrads& g_first,
                                  PixelRewardModel::PassGrads& g_second) {
    const std::vector<int> labels(lab.labels.begin() + begin, lab.labels.begin() + begin + count);
    const PreferenceLoss loss = preference_loss(masked_sums(first, batch.labelled_crops.first, begin),
                                                masked_sums(second, batch.labelled_crops.second, begin), labels);
    const double share = static_cast<double>(count) / lab.pairs;
    scatter(loss.grad_first, share, batch.labelled_crops.first, begin, g_first);
    scatter(loss.grad_second, share, batch.labelled_crops.second, begin, g_second);
    stats.labelled_loss += share * loss.loss;
    correct += loss.correct;
  });
  stats.accuracy = static_cast<double>(correct) / lab.pairs;
  stats.loss = stats.labelled_loss;
  if (unl.pairs > 0) {
    require(unl.length >= config.label_steps && (unl.length - config.label_steps) % 2 == 0,
            str("pixel SURF loss: unlabelled segments of ", unl.length, " steps have no central ", config.label_steps));
    CropConfig centre;
    centre.segment_length = unl.length;
    centre.base_length = config.label_steps;
    centre.crop_range = 0;
    const CropMasks central = centre_masks(unl.pairs, centre);
    model.member_passes(m, unl, [&](int begin, int count, const PixelRewardModel::PassReturns& first,
                                    const PixelRewardModel::PassReturns& second,
                                    PixelRewardModel::PassGrads& g_first, PixelRewardModel::PassGrads& g_second) {
      // The weak view: values only, no gradient flows through the pseudo-labels.
      const PseudoLabels pseudo = pseudo_labels(masked_sums(first, central.first, begin),
                                                masked_sums(second, central.second, begin), config.tau);
      const PreferenceLoss loss =
          preference_loss(masked_sums(first, batch.unlabelled_crops.first, begin),
                          masked_sums(second, batch.unlabelled_crops.second, begin), pseudo.labels, 0.0,
                          &pseudo.confident);
      const double share = static_cast<double>(count) / unl.pairs;
      scatter(loss.grad_first, config.lambda * share, batch.unlabelled_crops.first, begin, g_first);
      scatter(loss.grad_second, config.lambda * share, batch.unlabelled_crops.second, begin, g_second);
      stats.unlabelled_loss += share * loss.loss;
      stats.confident += pseudo.num_confident;
    });
    stats.loss += config.lambda * stats.unlabelled_loss;
    stats.unlabelled = unl.pairs;
  }
  return stats;
}

}  // namespace surf::reward
