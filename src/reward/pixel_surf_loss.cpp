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

// Masked per-pair sums of r̂ rows [offset, offset + pairs * length) (first sides) and the next block (second).
void masked_sums(const Matrix& r, int64_t offset, const PixelSegmentPairs& pairs, const Matrix& first_mask,
                 const Matrix& second_mask, Eigen::VectorXd& first, Eigen::VectorXd& second) {
  const int64_t rows = static_cast<int64_t>(pairs.pairs) * pairs.length;
  first.resize(pairs.pairs);
  second.resize(pairs.pairs);
  for (int p = 0; p < pairs.pairs; ++p) {
    double a = 0.0, b = 0.0;
    for (int i = 0; i < pairs.length; ++i) {
      const int64_t row = static_cast<int64_t>(p) * pairs.length + i;
      a += static_cast<double>(first_mask(p, i)) * r(offset + row, 0);
      b += static_cast<double>(second_mask(p, i)) * r(offset + rows + row, 0);
    }
    first(p) = a;
    second(p) = b;
  }
}

// dLoss/dr̂ of the rows of one side: weight * dLoss/dR_p * mask(p, i).
void scatter(const PreferenceLoss& loss, double weight, int64_t offset, const PixelSegmentPairs& pairs,
             const CropMasks& crops, Matrix& grad) {
  const int64_t rows = static_cast<int64_t>(pairs.pairs) * pairs.length;
  for (int p = 0; p < pairs.pairs; ++p)
    for (int i = 0; i < pairs.length; ++i) {
      const int64_t row = static_cast<int64_t>(p) * pairs.length + i;
      grad(offset + row, 0) = static_cast<float>(weight * loss.grad_first(p) * crops.first(p, i));
      grad(offset + rows + row, 0) = static_cast<float>(weight * loss.grad_second(p) * crops.second(p, i));
    }
}

void append(const PixelSegmentPairs& pairs, std::vector<std::uint8_t>& stacks, Matrix& actions, int64_t& row) {
  stacks.insert(stacks.end(), pairs.first_stacks.begin(), pairs.first_stacks.end());
  stacks.insert(stacks.end(), pairs.second_stacks.begin(), pairs.second_stacks.end());
  const int64_t n = pairs.first_actions.rows();
  actions.middleRows(row, n) = pairs.first_actions;
  actions.middleRows(row + n, n) = pairs.second_actions;
  row += 2 * n;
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
  const int64_t rows_l = checked_rows(lab, batch.labelled_crops, bytes, mc.action_dim, true, "labelled");
  const int64_t rows_u = checked_rows(unl, batch.unlabelled_crops, bytes, mc.action_dim, false, "unlabelled");
  for (int y : lab.labels) require(y == 0 || y == 1, "pixel SURF loss: labels must be 0 or 1");
  // One forward over [labelled first, labelled second, unlabelled first, unlabelled second].
  std::vector<std::uint8_t> stacks;
  stacks.reserve(static_cast<size_t>(2 * (rows_l + rows_u) * bytes));
  Matrix actions(2 * (rows_l + rows_u), mc.action_dim);
  int64_t row = 0;
  append(lab, stacks, actions, row);
  append(unl, stacks, actions, row);
  const Matrix& r = model.member_forward(m, stacks.data(), actions);
  Matrix grad = Matrix::Zero(r.rows(), 1);

  PixelSurfLossStats stats;
  Eigen::VectorXd first, second;
  masked_sums(r, 0, lab, batch.labelled_crops.first, batch.labelled_crops.second, first, second);
  const PreferenceLoss labelled = preference_loss(first, second, lab.labels);
  scatter(labelled, 1.0, 0, lab, batch.labelled_crops, grad);
  stats.labelled_loss = labelled.loss;
  stats.accuracy = static_cast<double>(labelled.correct) / lab.pairs;
  stats.loss = labelled.loss;
  if (unl.pairs > 0) {
    require(unl.length >= config.label_steps && (unl.length - config.label_steps) % 2 == 0,
            str("pixel SURF loss: unlabelled segments of ", unl.length, " steps have no central ", config.label_steps));
    CropConfig centre;
    centre.segment_length = unl.length;
    centre.base_length = config.label_steps;
    centre.crop_range = 0;
    const CropMasks central = centre_masks(unl.pairs, centre);
    Eigen::VectorXd c0, c1;  // the weak view: values only, no gradient flows through the pseudo-labels
    masked_sums(r, 2 * rows_l, unl, central.first, central.second, c0, c1);
    const PseudoLabels pseudo = pseudo_labels(c0, c1, config.tau);
    masked_sums(r, 2 * rows_l, unl, batch.unlabelled_crops.first, batch.unlabelled_crops.second, first, second);
    const PreferenceLoss unlabelled = preference_loss(first, second, pseudo.labels, 0.0, &pseudo.confident);
    scatter(unlabelled, config.lambda, 2 * rows_l, unl, batch.unlabelled_crops, grad);
    stats.unlabelled_loss = unlabelled.loss;
    stats.loss += config.lambda * unlabelled.loss;
    stats.confident = pseudo.num_confident;
    stats.unlabelled = unl.pairs;
  }
  model.member_backward(m, grad);
  return stats;
}

}  // namespace surf::reward
