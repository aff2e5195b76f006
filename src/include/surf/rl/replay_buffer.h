// SAC replay buffer: fixed capacity, uniform sampling with replacement, bulk reward relabelling.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "surf/common/rng.h"
#include "surf/nn/tensor.h"

namespace surf::rl {

using nn::Matrix;

// A sampled minibatch; rows are transitions. reward, not_done and not_done_no_max are [batch, 1]; bonus is
// [batch, 1] from a buffer with a bonus column (RUNE), else empty.
struct Batch {
  Matrix obs, action, reward, next_obs, not_done, not_done_no_max, bonus;
  int64_t size() const { return obs.rows(); }
};

// Rewrites rewards: given obs [n, obs_dim] and action [n, action_dim], writes reward [n, 1] (resize it).
using RewardFunction = std::function<void(const Matrix& obs, const Matrix& action, Matrix& reward)>;
// The same writing the bonus column [n, 1] too.
using RewardBonusFunction =
    std::function<void(const Matrix& obs, const Matrix& action, Matrix& reward, Matrix& bonus)>;

class ReplayBuffer {
 public:
  // with_bonus: a second reward column (RUNE's intrinsic bonus), written at insertion and by relabel_with_bonus.
  ReplayBuffer(int obs_dim, int action_dim, int64_t capacity, bool with_bonus = false);

  // Stores one transition (overwrites the oldest once full). done = episode ended (any reason);
  // done_no_max = ended by a true terminal state, not the time limit (the bootstrap mask of the critic).
  // `bonus` goes to the bonus column (must be 0 without one).
  void add(const Eigen::VectorXf& obs, const Eigen::VectorXf& action, float reward,
           const Eigen::VectorXf& next_obs, bool done, bool done_no_max, float bonus = 0.0f);

  // `batch` indices uniform with replacement from [0, size()). Requires size() > 0.
  void sample(int batch, Rng& rng, Batch& out) const;
  // QPA's hybrid replay: `uniform` rows uniform with replacement from [0, size()), then `recent` rows uniform
  // with replacement from the last `recent_steps` stored transitions (storage order; [next - recent_steps, next)
  // before the buffer wraps). Requires 0 < recent_steps <= size().
  void sample_hybrid(int uniform, int recent, int64_t recent_steps, Rng& rng, Batch& out) const;
  // Gathers the given rows (for tests and for callers with their own sampling).
  void gather(const std::vector<int64_t>& indices, Batch& out) const;

  // Recomputes every stored reward with `f`, in chunks of `chunk` transitions (the reference uses 200).
  void relabel(const RewardFunction& f, int chunk = 200);
  // The same for rewards and the bonus column together (requires has_bonus()).
  void relabel_with_bonus(const RewardBonusFunction& f, int chunk = 200);

  int obs_dim() const { return obs_dim_; }
  int action_dim() const { return action_dim_; }
  int64_t capacity() const { return capacity_; }
  int64_t size() const { return full_ ? capacity_ : next_; }
  bool full() const { return full_; }
  bool has_bonus() const { return with_bonus_; }
  // Index of the next write (== size() until the buffer wraps).
  int64_t next_index() const { return next_; }
  // The first size() rows of each store (row i = transition i in storage order).
  Eigen::Map<const Matrix> observations() const { return {obs_.data(), size(), obs_dim_}; }
  Eigen::Map<const Matrix> actions() const { return {action_.data(), size(), action_dim_}; }
  Eigen::Map<const Matrix> rewards() const { return {reward_.data(), size(), 1}; }
  Eigen::Map<const Matrix> bonuses() const { return {bonus_.data(), with_bonus_ ? size() : 0, 1}; }
  Eigen::Map<const Matrix> next_observations() const { return {next_obs_.data(), size(), obs_dim_}; }

  // Versioned "replay" checkpoint file (only the size() stored rows are written; version 2 adds the bonus
  // column, written only by a buffer that has one, so files without it are unchanged).
  void save(const std::string& path) const;
  // Requires matching obs/action dims; the capacity of this buffer must hold the stored rows.
  void load(const std::string& path);

 private:
  void resize_batch(int64_t batch, Batch& out) const;
  void copy_row(int64_t from, int64_t to, Batch& out) const;

  int obs_dim_, action_dim_;
  int64_t capacity_;
  bool with_bonus_ = false;
  int64_t next_ = 0;
  bool full_ = false;
  Matrix obs_, action_, reward_, next_obs_, not_done_, not_done_no_max_, bonus_;
};

}  // namespace surf::rl
