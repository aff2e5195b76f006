// GCC 12 reports a false -Wmaybe-uninitialized inside Eigen's AVX-512 GEMM / reductions used below.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include "surf/rl/state_entropy.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "surf/common/check.h"
#include "surf/nn/loss.h"
#include "surf/nn/serialize.h"

namespace surf::rl {

void RunningMeanStd::update(const Eigen::Ref<const Eigen::VectorXf>& values) {
  const int64_t n = values.size();
  require(n >= 2, str("running std: need >= 2 values for an unbiased batch variance, got ", n));
  require(values.allFinite(), "running std: values contain NaN / inf");
  double batch_mean = 0.0, batch_var = 0.0;
  for (int64_t i = 0; i < n; ++i) batch_mean += values(i);
  batch_mean /= double(n);
  for (int64_t i = 0; i < n; ++i) batch_var += (values(i) - batch_mean) * (values(i) - batch_mean);
  batch_var /= double(n - 1);
  const double delta = batch_mean - mean_;
  const double total = count_ + double(n);
  mean_ = mode_ == RunningMeanUpdate::kReference ? mean_ + delta + double(n) / total
                                                 : mean_ + delta * double(n) / total;
  const double m2 = var_ * count_ + batch_var * double(n) + delta * delta * count_ * double(n) / total;
  var_ = m2 / total;
  count_ = total;
}

double RunningMeanStd::std() const { return std::sqrt(var_); }

void RunningMeanStd::write(nn::BinaryWriter& out) const {
  out.f64("rms_mean", mean_);
  out.f64("rms_var", var_);
  out.f64("rms_count", count_);
}

void RunningMeanStd::read(nn::BinaryReader& in) {
  const double mean = in.f64("rms_mean"), var = in.f64("rms_var"), count = in.f64("rms_count");
  require(std::isfinite(mean) && std::isfinite(var) && var >= 0 && count > 0, "running std: corrupt stored state");
  mean_ = mean;
  var_ = var;
  count_ = count;
}

struct KnnDistance::Impl {
  nn::Matrix centred_batch;
  Eigen::MatrixXf chunk_t;  // centred buffer chunk, transposed: [dim, chunk] (column j = buffer row)
  nn::Matrix tile;          // [tile rows, chunk] products
  Eigen::VectorXf batch_norm, chunk_norm;
};

KnnDistance::KnnDistance() : impl_(std::make_unique<Impl>()) {}
KnnDistance::~KnnDistance() = default;

namespace {

// Inserts (dist, index) into an ascending list of `keep` entries if it beats the last one.
inline void insert_candidate(float dist, int64_t index, float* best, int64_t* best_index, int keep) {
  int pos = keep - 1;
  while (pos > 0 && best[pos - 1] > dist) {
    best[pos] = best[pos - 1];
    best_index[pos] = best_index[pos - 1];
    --pos;
  }
  best[pos] = dist;
  best_index[pos] = index;
}

}  // namespace

Eigen::VectorXf KnnDistance::compute(const nn::Matrix& batch, const float* buffer, int64_t count, int k, int chunk) {
  const int64_t b = batch.rows(), d = batch.cols();
  require(k >= 0, str("k-NN: k must be >= 0, got ", k));
  require(b > 0 && d > 0, "k-NN: empty batch");
  require(buffer && count >= k + 1, str("k-NN: need >= k + 1 = ", k + 1, " buffer rows, got ", count));
  require(chunk > 0, "k-NN: chunk must be > 0");
  nn::require_finite(batch, "k-NN batch");
  Impl& s = *impl_;
  // Centring on the batch mean keeps ||x||^2 + ||y||^2 - 2 x.y accurate in fp32 (distances are shift-invariant).
  const Eigen::RowVectorXf centre = batch.colwise().sum() / float(b);
  s.centred_batch = batch.rowwise() - centre;
  s.batch_norm = s.centred_batch.rowwise().squaredNorm();

  // Per batch row the `keep` smallest approximate squared distances (ascending) and their buffer rows; the
  // exact distances of these few candidates are measured at the end.
  const int keep = k + 1 + 4;
  std::vector<float> best(b * keep, std::numeric_limits<float>::infinity());
  std::vector<int64_t> best_index(b * keep, -1);
  Eigen::Map<const nn::Matrix> all(buffer, count, d);
  constexpr int64_t kTileRows = 64;  // a tile of products stays in cache while it is scanned
  constexpr int kLanes = 16;
  for (int64_t start = 0; start < count; start += chunk) {
    const int64_t rows = std::min<int64_t>(chunk, count - start);
    s.chunk_t = (all.middleRows(start, rows).rowwise() - centre).transpose();
    require(s.chunk_t.allFinite(), "k-NN: buffer observations contain NaN / inf");
    s.chunk_norm = s.chunk_t.colwise().squaredNorm().transpose();
    for (int64_t r0 = 0; r0 < b; r0 += kTileRows) {
      const int64_t tile_rows = std::min(kTileRows, b - r0);
      s.tile.noalias() = s.centred_batch.middleRows(r0, tile_rows) * s.chunk_t;
      for (int64_t ti = 0; ti < tile_rows; ++ti) {
        const int64_t i = r0 + ti;
        float* row_best = best.data() + i * keep;
        int64_t* row_index = best_index.data() + i * keep;
        const float* cross = s.tile.row(ti).data();
        const float* norm = s.chunk_norm.data();
        const float xi = s.batch_norm(i);
        int64_t j = 0;
        for (; j + kLanes <= rows; j += kLanes) {
          // Vectorisable filter: most blocks have no candidate below the current threshold.
          const float threshold = row_best[keep - 1];
          float dist[kLanes];
          bool any = false;
          for (int u = 0; u < kLanes; ++u) {
            dist[u] = xi + norm[j + u] - 2.0f * cross[j + u];
            any |= dist[u] < threshold;
          }
          if (!any) continue;
          for (int u = 0; u < kLanes; ++u)
            if (dist[u] < row_best[keep - 1]) insert_candidate(dist[u], start + j + u, row_best, row_index, keep);
        }
        for (; j < rows; ++j) {
          const float dist = xi + norm[j] - 2.0f * cross[j];
          if (dist < row_best[keep - 1]) insert_candidate(dist, start + j, row_best, row_index, keep);
        }
      }
    }
  }
  // Exact distances of the candidates, then the (k+1)-th smallest.
  Eigen::VectorXf out(b);
  std::vector<double> exact;
  for (int64_t i = 0; i < b; ++i) {
    exact.clear();
    for (int c = 0; c < keep; ++c) {
      const int64_t j = best_index[i * keep + c];
      if (j < 0) continue;
      double sum = 0.0;
      for (int64_t q = 0; q < d; ++q) {
        const double diff = double(batch(i, q)) - double(all(j, q));
        sum += diff * diff;
      }
      exact.push_back(std::sqrt(sum));
    }
    std::nth_element(exact.begin(), exact.begin() + k, exact.end());
    out(i) = static_cast<float>(exact[k]);
  }
  return out;
}

StateEntropyReward::StateEntropyReward(StateEntropyConfig config) : config_(config), stats_(config.mean_update) {
  require(config_.k >= 0, str("state entropy: k must be >= 0, got ", config_.k));
  require(config_.chunk > 0, "state entropy: chunk must be > 0");
}

void StateEntropyReward::compute(const nn::Matrix& batch_obs, const float* buffer_obs, int64_t count,
                                 nn::Matrix& reward) {
  const Eigen::VectorXf distance = knn_.compute(batch_obs, buffer_obs, count, config_.k, config_.chunk);
  stats_.update(distance);
  reward = (distance / float(stats_.std())).eval();
}

void StateEntropyReward::compute(const nn::Matrix& batch_obs, const Eigen::Ref<const nn::Matrix>& buffer_obs,
                                 nn::Matrix& reward) {
  require(buffer_obs.cols() == batch_obs.cols(), str("state entropy: buffer obs have ", buffer_obs.cols(),
                                                     " columns, the batch ", batch_obs.cols()));
  require(buffer_obs.outerStride() == buffer_obs.cols(), "state entropy: buffer obs must be contiguous rows");
  compute(batch_obs, buffer_obs.data(), buffer_obs.rows(), reward);
}

}  // namespace surf::rl
