#include "surf/reward/reward_update.h"

#include <algorithm>
#include <numeric>

#include "surf/common/check.h"
#include "surf/reward/preference_loss.h"
#include "reward/pair_batch.h"

namespace surf::reward {

namespace {

std::vector<int64_t> permutation(int64_t n, Rng& rng) {
  std::vector<int64_t> p(n);
  std::iota(p.begin(), p.end(), 0);
  for (int64_t i = n - 1; i > 0; --i) std::swap(p[i], p[rng.integer(0, i)]);  // Fisher-Yates
  return p;
}

// The compact unlabelled path pays an extra inference pass (~1/3 of a training pass); it wins below this
// confident fraction.
constexpr double kCompactBelow = 0.6;
// Smallest compact block (pairs), so the number of distinct net shapes stays small.
constexpr int kMinCompactPairs = 32;

}  // namespace

using detail::Block;

namespace {

// QPA's labelled loss on a gathered block (qpa_crops.h): per-step outputs -> crop returns -> mean CE over the
// crops (labels repeated) -> the block's output gradient. r0 / r1 receive the crop returns.
PreferenceLoss qpa_labelled_loss(const Matrix& out, Block& b, const std::vector<int>& labels,
                                 const QpaCropConfig& qpa, double label_margin, Rng& rng, Eigen::VectorXd& r0,
                                 Eigen::VectorXd& r1) {
  const std::vector<QpaCrop> crops = sample_qpa_crops(b.pairs, qpa, rng);
  const int64_t s = b.length;
  const Eigen::Map<const Matrix> first(out.data(), b.pairs, s), second(out.data() + b.padded * s, b.pairs, s);
  qpa_crop_returns(first, second, crops, qpa.crops, r0, r1);
  std::vector<int> repeated(crops.size());
  for (size_t j = 0; j < crops.size(); ++j) repeated[j] = labels[j / qpa.crops];
  const PreferenceLoss loss = preference_loss(r0, r1, repeated, label_margin);
  if (b.grad.rows() != b.input.rows()) b.grad.resize(b.input.rows(), 1);
  b.grad.setZero();  // padding and steps no crop covers
  Eigen::Map<Matrix> grad_first(b.grad.data(), b.pairs, s), grad_second(b.grad.data() + b.padded * s, b.pairs, s);
  qpa_crop_backward(loss.grad_first, loss.grad_second, crops, qpa.crops, 1.0, grad_first, grad_second);
  return loss;
}

}  // namespace

using detail::select_pairs;
using detail::gather;
using detail::padded_pairs;
using detail::scatter;
using detail::sums;

void PebbleUpdateConfig::validate() const {
  require(max_epochs >= 0, str("pebble update: max_epochs must be >= 0, got ", max_epochs));
  require(batch_size > 0, str("pebble update: batch_size must be > 0, got ", batch_size));
  if (qpa_crops) qpa.validate();
}

RewardUpdateStats pebble_update(RewardEnsemble& ensemble, const PairStore& labelled, const PebbleUpdateConfig& config,
                                Rng& rng) {
  config.validate();
  require(labelled.labelled(), "pebble update: the store must be a labelled store");
  require(labelled.size() > 0, "pebble update: no labelled pairs");
  require(labelled.feature_dim() == ensemble.config().input_dim(),
          str("pebble update: store feature dim ", labelled.feature_dim(), ", ensemble input ",
              ensemble.config().input_dim()));
  const int64_t n = labelled.size();
  const int members = ensemble.size();
  const int64_t batches = (n + config.batch_size - 1) / config.batch_size;
  const int64_t per_pair = config.qpa_crops ? config.qpa.crops : 1;  // accuracy counts crops with QPA's
  RewardUpdateStats stats;
  Block block;
  Eigen::VectorXd r0, r1;
  for (int epoch = 0; epoch < config.max_epochs; ++epoch) {
    std::vector<std::vector<int64_t>> perms;
    for (int m = 0; m < members; ++m) perms.push_back(permutation(n, rng));
    std::vector<int64_t> correct(members, 0);
    double loss_sum = 0.0;
    for (int64_t b = 0; b < batches; ++b) {
      const int64_t start = b * config.batch_size;
      const int count = static_cast<int>(std::min<int64_t>(config.batch_size, n - start));
      ensemble.optimizer().zero_grad();
      double step_loss = 0.0;
      for (int m = 0; m < members; ++m) {
        gather(labelled, perms[m], start, count, padded_pairs(count, config.batch_size), block);
        std::vector<int> labels(count);
        for (int i = 0; i < count; ++i) labels[i] = labelled.label(perms[m][start + i]);
        nn::Mlp& net = ensemble.member(m);
        const Matrix& out = net.forward(block.input);
        if (config.qpa_crops) {
          const PreferenceLoss loss =
              qpa_labelled_loss(out, block, labels, config.qpa, config.label_margin, rng, r0, r1);
          correct[m] += loss.correct;
          step_loss += loss.loss;
          net.backward(block.grad, nn::GradMode::kParamsOnly);
          continue;
        }
        sums(out, block, nullptr, r0, r1);
        const PreferenceLoss loss = preference_loss(r0, r1, labels, config.label_margin);
        correct[m] += loss.correct;
        step_loss += loss.loss;
        scatter(loss, 1.0, nullptr, block);
        net.backward(block.grad, nn::GradMode::kParamsOnly);
      }
      ensemble.optimizer().step();
      ++stats.steps;
      loss_sum += step_loss / members;
      if (config.progress) {
        int64_t right = 0;
        for (int64_t c : correct) right += c;
        config.progress(stats.steps, int64_t(config.max_epochs) * batches,
                        double(right) / double(members * per_pair * std::min<int64_t>(n, start + count)));
      }
    }
    ++stats.epochs;
    double accuracy = 0.0;
    for (int m = 0; m < members; ++m) accuracy += double(correct[m]) / double(n * per_pair);
    stats.accuracy = accuracy / members;
    stats.labelled_loss = loss_sum / double(batches);
    if (stats.accuracy > config.stop_accuracy) break;
  }
  return stats;
}

void SurfUpdateConfig::validate() const {
  require(reward_update >= 0, str("surf update: reward_update must be >= 0, got ", reward_update));
  require(batch_size > 0 && mu >= 1, str("surf update: batch_size > 0 and mu >= 1 required, got ", batch_size, ", ",
                                         mu));
  require(lambda >= 0.0, str("surf update: lambda must be >= 0, got ", lambda));
  require(tau >= 0.5 && tau <= 1.0, str("surf update: tau must be in [0.5, 1], got ", tau));
  require(stop_accuracy >= 0.0 && stop_accuracy <= 1.0,
          str("surf update: stop_accuracy must be in [0, 1], got ", stop_accuracy));
  require(!(qpa_crops && tda), "surf update: QPA's crops and TDA both crop the labelled pairs; turn one off");
  crop.validate();
  if (qpa_crops) {
    qpa.validate();
    require(qpa.segment_length == crop.segment_length, "surf update: QPA crops and the stores differ in length");
  }
}

int64_t surf_iterations(int reward_update, int64_t num_labelled, int batch_size) {
  require(reward_update >= 0 && num_labelled >= 0 && batch_size > 0, "surf_iterations: bad arguments");
  return (int64_t(reward_update) * num_labelled + batch_size - 1) / batch_size;
}

RewardUpdateStats surf_update(RewardEnsemble& ensemble, const PairStore& labelled, const PairStore* unlabelled,
                              const SurfUpdateConfig& config, Rng& rng) {
  config.validate();
  const int s = config.crop.segment_length;
  require(labelled.labelled() && labelled.size() > 0, "surf update: needs a non-empty labelled store");
  require(labelled.length() == s, str("surf update: labelled segments have ", labelled.length(),
                                      " steps, the crop config expects ", s));
  require(labelled.feature_dim() == ensemble.config().input_dim(), "surf update: store / ensemble dims differ");
  const bool ssl = config.ssl && unlabelled && unlabelled->size() > 0;
  require(!config.ssl || ssl, "surf update: ssl is on but the unlabelled store is missing or empty");
  if (ssl) {
    require(unlabelled->length() == s && unlabelled->feature_dim() == labelled.feature_dim(),
            "surf update: unlabelled store shape differs from the labelled store");
  }
  const int members = ensemble.size();
  const int obs_dim = ensemble.config().obs_dim;
  const int64_t n_l = labelled.size(), n_u = ssl ? unlabelled->size() : 0;
  const int batch_u = config.batch_size * config.mu;
  const int64_t iterations =
      config.iterations > 0 ? config.iterations : surf_iterations(config.reward_update, n_l, config.batch_size);
  const bool augment = config.augmentation.kind != StateAugmentation::kNone;
  auto backward = [&config](nn::Mlp& net, const Matrix& grad) {
    if (config.skip_zero_gradient_rows)
      net.backward_params_skipping_zero_rows(grad);
    else
      net.backward(grad, nn::GradMode::kParamsOnly);
  };

  auto new_perms = [&](int64_t n) {
    std::vector<std::vector<int64_t>> perms;
    for (int m = 0; m < members; ++m) perms.push_back(permutation(n, rng));
    return perms;
  };
  std::vector<std::vector<int64_t>> perm_l = new_perms(n_l), perm_u;
  if (ssl) perm_u = new_perms(n_u);
  int64_t start_l = 0, start_u = 0;

  RewardUpdateStats stats;
  Block lab, unl, compact_block;
  std::vector<double> confident_fraction(members, 0.0);  // per member, at its last iteration
  Eigen::VectorXd r0, r1, c0, c1;
  Matrix clean_out;
  int64_t correct = 0, seen = 0, confident = 0, unlabelled_seen = 0;
  double loss_l_sum = 0.0, loss_u_sum = 0.0;
  const CropMasks centre_l = centre_masks(std::min<int64_t>(config.batch_size, n_l), config.crop);
  const CropMasks centre_u = centre_masks(ssl ? std::min<int64_t>(batch_u, n_u) : 0, config.crop);

  for (int64_t it = 0; it < iterations; ++it) {
    const int count_l = static_cast<int>(std::min<int64_t>(config.batch_size, n_l - start_l));
    const int count_u = ssl ? static_cast<int>(std::min<int64_t>(batch_u, n_u - start_u)) : 0;
    ensemble.optimizer().zero_grad();
    for (int m = 0; m < members; ++m) {
      nn::Mlp& net = ensemble.member(m);
      // Labelled batch: cropped returns (or the centre window without TDA).
      gather(labelled, perm_l[m], start_l, count_l, padded_pairs(count_l, config.batch_size), lab);
      std::vector<int> labels(count_l);
      for (int i = 0; i < count_l; ++i) labels[i] = labelled.label(perm_l[m][start_l + i]);
      if (augment) augment_states(lab.input, s, obs_dim, config.augmentation, rng);
      if (config.qpa_crops) {  // QPA: the mean loss over crops of the labelled window
        const Matrix& out = net.forward(lab.input);
        const PreferenceLoss loss = qpa_labelled_loss(out, lab, labels, config.qpa, config.label_margin, rng, r0, r1);
        correct += loss.correct;
        seen += int64_t(count_l) * config.qpa.crops;
        loss_l_sum += loss.loss;
        backward(net, lab.grad);
      } else {
        const CropMasks masks_l = config.tda ? sample_crop_masks(count_l, config.crop, rng) : centre_l;
        const Matrix& out = net.forward(lab.input);
        sums(out, lab, &masks_l, r0, r1);
        const PreferenceLoss loss = preference_loss(r0, r1, labels, config.label_margin);
        correct += loss.correct;
        seen += count_l;
        loss_l_sum += loss.loss;
        scatter(loss, 1.0, &masks_l, lab);
        backward(net, lab.grad);
      }
      if (!ssl) continue;
      // Unlabelled batch: pseudo-labels from the member's own centre-window returns (no gradient), loss on the
      // strong (cropped / augmented) view, masked by confidence, averaged over the whole batch.
      gather(*unlabelled, perm_u[m], start_u, count_u, batch_u, unl);
      const CropMasks masks_u = config.tda ? sample_crop_masks(count_u, config.crop, rng) : centre_u;
      // Compact path: when few pairs were confident last time, pseudo-label with an inference pass and train
      // only on the confident pairs (the others have exactly zero gradient). Otherwise one training pass
      // serves both views.
      const bool compact = (config.skip_unconfident_pairs && confident_fraction[m] < kCompactBelow) || augment;
      PseudoLabels pseudo;
      if (compact) {
        net.predict(unl.input, clean_out);
        sums(clean_out, unl, &centre_u, c0, c1);
        pseudo = pseudo_labels(c0, c1, config.tau);
      }
      if (augment) augment_states(unl.input, s, obs_dim, config.augmentation, rng);
      if (compact && config.skip_unconfident_pairs) {
        std::vector<int> keep;
        for (int i = 0; i < count_u; ++i)
          if (pseudo.confident(i) > 0) keep.push_back(i);
        confident_fraction[m] = double(keep.size()) / double(std::max(count_u, 1));
        confident += pseudo.num_confident;
        unlabelled_seen += count_u;
        if (keep.empty()) continue;
        const int n_keep = static_cast<int>(keep.size());
        select_pairs(unl, keep, std::max(kMinCompactPairs, padded_pairs(n_keep, batch_u)), compact_block);
        CropMasks kept_masks{Matrix(n_keep, s), Matrix(n_keep, s)};
        std::vector<int> kept_labels(n_keep);
        for (int k = 0; k < n_keep; ++k) {
          kept_masks.first.row(k) = masks_u.first.row(keep[k]);
          kept_masks.second.row(k) = masks_u.second.row(keep[k]);
          kept_labels[k] = pseudo.labels[keep[k]];
        }
        const Matrix& out = net.forward(compact_block.input);
        sums(out, compact_block, &kept_masks, r0, r1);
        // Mean over the WHOLE unlabelled batch: rescale the kept pairs' mean by n_keep / count_u.
        const double share = double(n_keep) / double(count_u);
        const PreferenceLoss loss = preference_loss(r0, r1, kept_labels);
        loss_u_sum += loss.loss * share;
        scatter(loss, config.lambda * share, &kept_masks, compact_block);
        backward(net, compact_block.grad);
        continue;
      }
      const Matrix& out = net.forward(unl.input);
      if (!compact) {
        sums(out, unl, &centre_u, c0, c1);
        pseudo = pseudo_labels(c0, c1, config.tau);
      }
      confident_fraction[m] = double(pseudo.num_confident) / double(std::max(count_u, 1));
      sums(out, unl, &masks_u, r0, r1);
      const PreferenceLoss loss = preference_loss(r0, r1, pseudo.labels, 0.0, &pseudo.confident);
      confident += pseudo.num_confident;
      unlabelled_seen += count_u;
      loss_u_sum += loss.loss;
      scatter(loss, config.lambda, &masks_u, unl);
      backward(net, unl.grad);
    }
    ensemble.optimizer().step();
    ++stats.steps;
    if (config.progress) config.progress(stats.steps, iterations, double(correct) / double(std::max<int64_t>(seen, 1)));
    const bool stop = config.stop_accuracy > 0.0 && seen > 0 && double(correct) / double(seen) >= config.stop_accuracy;
    // Walk the permutations; at the end of a pass every member is reshuffled (reference behaviour).
    start_l += count_l;
    if (start_l >= n_l) {
      perm_l = new_perms(n_l);
      start_l = 0;
    }
    if (ssl) {
      start_u += count_u;
      if (start_u >= n_u) {
        perm_u = new_perms(n_u);
        start_u = 0;
      }
    }
    if (stop) break;
  }
  if (stats.steps > 0) {
    stats.accuracy = double(correct) / double(std::max<int64_t>(seen, 1));
    stats.labelled_loss = loss_l_sum / double(stats.steps * members);
    stats.unlabelled_loss = ssl ? loss_u_sum / double(stats.steps * members) : 0.0;
    stats.confident_fraction = ssl ? double(confident) / double(std::max<int64_t>(unlabelled_seen, 1)) : 0.0;
  }
  return stats;
}

}  // namespace surf::reward
