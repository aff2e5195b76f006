#include "surf/loop/pixel_surf.h"

#include <algorithm>
#include <numeric>

#include "surf/common/check.h"

namespace surf {
namespace {

std::vector<std::vector<size_t>> permutations(int members, size_t n, Rng& rng) {
  std::vector<std::vector<size_t>> out(members, std::vector<size_t>(n));
  for (auto& order : out) {
    std::iota(order.begin(), order.end(), size_t{0});
    std::shuffle(order.begin(), order.end(), rng.engine());
  }
  return out;
}

}  // namespace

void PixelSurfSpec::validate(const PixelQuerySpec& query) const {
  require(reward_update >= 1 && batch >= 1 && unlabelled_batch >= 1,
          "pixel SURF: reward_update, batch and unlabelled_batch must be >= 1");
  require(crop >= 0 && crop < query.label_steps && crop <= 2 * query.shift,
          str("pixel SURF: crop ", crop, " must lie in [0, min(H - 1, 2w = ", 2 * query.shift, ")]"));
  require(tau >= 0.5 && tau <= 1.0 && lambda >= 0.0, "pixel SURF: tau must lie in [0.5, 1] and lambda be >= 0");
}

int64_t pixel_surf_iterations(int reward_update, int64_t labelled, int batch) {
  require(reward_update >= 0 && labelled >= 0 && batch >= 1, "pixel_surf_iterations: bad arguments");
  return static_cast<int64_t>(reward_update) * ((labelled + batch - 1) / batch);
}

PixelSurfStats train_surf_pixel(reward::PixelRewardModel& model, const rl::FrameReplay& replay,
                                const PixelQuerySpec& query, const std::vector<PixelPair>& labelled,
                                const std::vector<PixelPair>& unlabelled, const PixelSurfSpec& spec, Rng& rng) {
  spec.validate(query);
  require(!labelled.empty(), "train_surf_pixel: no labelled pairs");
  for (const PixelPair& p : labelled) require(p.label == 0 || p.label == 1, "train_surf_pixel: unlabelled pair");
  const bool ssl = spec.ssl && !unlabelled.empty();
  require(!spec.ssl || ssl, "train_surf_pixel: ssl is on but the unlabelled pool is empty");
  const int members = model.config().members;
  reward::CropConfig crop;
  crop.segment_length = query.stored_steps();
  crop.base_length = query.label_steps;
  crop.crop_range = spec.crop;
  reward::PixelSurfLossConfig loss;
  loss.label_steps = query.label_steps;
  loss.tau = spec.tau;
  loss.lambda = spec.lambda;

  const int64_t iterations = pixel_surf_iterations(spec.reward_update, static_cast<int64_t>(labelled.size()),
                                                   spec.batch);
  auto perm_l = permutations(members, labelled.size(), rng);
  std::vector<std::vector<size_t>> perm_u;
  if (ssl) perm_u = permutations(members, unlabelled.size(), rng);
  size_t start_l = 0, start_u = 0;
  PixelSurfStats stats;
  reward::PixelSurfBatch batch;
  std::vector<PixelPair> chunk;
  auto take = [&](const std::vector<PixelPair>& from, const std::vector<size_t>& order, size_t start, size_t count) {
    chunk.clear();
    for (size_t i = start; i < start + count; ++i) chunk.push_back(from[order[i]]);
    return chunk;
  };
  for (int64_t it = 0; it < iterations; ++it) {
    const size_t count_l = std::min<size_t>(spec.batch, labelled.size() - start_l);
    const size_t count_u = ssl ? std::min<size_t>(spec.unlabelled_batch, unlabelled.size() - start_u) : 0;
    for (int m = 0; m < members; ++m) {
      gather_pixel_pairs(replay, query, take(labelled, perm_l[m], start_l, count_l), batch.labelled);
      batch.labelled_crops = spec.tda ? reward::sample_crop_masks(static_cast<int>(count_l), crop, rng)
                                      : reward::centre_masks(static_cast<int>(count_l), crop);
      if (ssl) {
        gather_pixel_pairs(replay, query, take(unlabelled, perm_u[m], start_u, count_u), batch.unlabelled);
        batch.unlabelled_crops = spec.tda ? reward::sample_crop_masks(static_cast<int>(count_u), crop, rng)
                                          : reward::centre_masks(static_cast<int>(count_u), crop);
      } else {
        gather_pixel_pairs(replay, query, {}, batch.unlabelled);
        batch.unlabelled_crops = reward::centre_masks(0, crop);
      }
      model.zero_grad();  // every member's: the others step on their momentum alone (S's side effect)
      const reward::PixelSurfLossStats s = reward::pixel_surf_member_loss(model, m, batch, loss);
      model.adam_step();
      stats.accuracy += s.accuracy;
      stats.labelled_loss += s.labelled_loss;
      stats.unlabelled_loss += s.unlabelled_loss;
      stats.confident += s.confident;
      stats.unlabelled_seen += s.unlabelled;
    }
    ++stats.iterations;
    start_l += count_l;
    if (start_l >= labelled.size()) {
      perm_l = permutations(members, labelled.size(), rng);
      start_l = 0;
    }
    if (ssl) {
      start_u += count_u;
      if (start_u >= unlabelled.size()) {
        perm_u = permutations(members, unlabelled.size(), rng);
        start_u = 0;
      }
    }
  }
  const double steps = static_cast<double>(std::max<int64_t>(1, stats.iterations * members));
  stats.accuracy /= steps;
  stats.labelled_loss /= steps;
  stats.unlabelled_loss /= steps;
  return stats;
}

}  // namespace surf
