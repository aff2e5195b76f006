// PEBBLE's unsupervised pre-training reward (spec §6.1): the k-NN particle estimate of state entropy, the raw
// L2 distance from each batch state to its (k+1)-th nearest neighbour among all replay-buffer observations
// (self included at distance 0), normalised by a running standard deviation.
#pragma once

#include <cstdint>
#include <memory>

#include <Eigen/Core>

#include "surf/nn/tensor.h"

namespace surf::nn {
class BinaryWriter;
class BinaryReader;
}  // namespace surf::nn

namespace surf::rl {

// How the running mean is updated. The reference adds n_b / (n + n_b) instead of multiplying the delta by it
// (pokaxpoka/B_Pref PR #3, unmerged); only the std is used, and it depends on the mean through the delta.
enum class RunningMeanUpdate {
  kReference,  // new_mean = mean + delta + n_b / (n + n_b)  (faithful, default)
  kCorrected,  // new_mean = mean + delta * n_b / (n + n_b)
};

// Running mean / variance from batch moments (Chan et al.), starting at mean 0, var 1, count 1e-4.
class RunningMeanStd {
 public:
  explicit RunningMeanStd(RunningMeanUpdate mode = RunningMeanUpdate::kReference) : mode_(mode) {}
  // Batch mean and unbiased batch variance (torch.var) of `values`; needs >= 2 finite values.
  void update(const Eigen::Ref<const Eigen::VectorXf>& values);
  double mean() const { return mean_; }
  double var() const { return var_; }
  double count() const { return count_; }
  double std() const;
  void write(nn::BinaryWriter& out) const;
  void read(nn::BinaryReader& in);

 private:
  RunningMeanUpdate mode_;
  double mean_ = 0.0, var_ = 1.0, count_ = 1e-4;
};

struct StateEntropyConfig {
  int k = 5;  // topK: distance to the (k+1)-th nearest neighbour, self included
  RunningMeanUpdate mean_update = RunningMeanUpdate::kReference;
  int chunk = 2048;  // buffer rows per block of the distance product
};

// For each row of `batch` [B, d], the L2 distance to its (k+1)-th nearest row among `count` rows of `buffer`
// (row-major [count, d]). Distances come from matrix products over blocks of the buffer (on centred data),
// with the few nearest candidates re-measured exactly. Requires count >= k + 1.
class KnnDistance {
 public:
  KnnDistance();
  ~KnnDistance();
  KnnDistance(const KnnDistance&) = delete;
  KnnDistance& operator=(const KnnDistance&) = delete;
  Eigen::VectorXf compute(const nn::Matrix& batch, const float* buffer, int64_t count, int k, int chunk = 2048);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

class StateEntropyReward {
 public:
  explicit StateEntropyReward(StateEntropyConfig config = {});

  // reward [B, 1] = knn_distance / running_std, the stats updated with this batch's distances first (as the
  // reference). `buffer_obs` is the replay buffer's observations, row-major [count, obs_dim].
  void compute(const nn::Matrix& batch_obs, const float* buffer_obs, int64_t count, nn::Matrix& reward);
  // The same from an Eigen view of the buffer's observations (e.g. ReplayBuffer::observations()).
  void compute(const nn::Matrix& batch_obs, const Eigen::Ref<const nn::Matrix>& buffer_obs, nn::Matrix& reward);

  const StateEntropyConfig& config() const { return config_; }
  const RunningMeanStd& stats() const { return stats_; }
  // The running stats belong in checkpoints (they change every pre-training step).
  void write(nn::BinaryWriter& out) const { stats_.write(out); }
  void read(nn::BinaryReader& in) { stats_.read(in); }

 private:
  StateEntropyConfig config_;
  RunningMeanStd stats_;
  KnnDistance knn_;
};

}  // namespace surf::rl
