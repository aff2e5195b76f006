#include "surf/rl/replay_buffer.h"

#include <algorithm>

#include "surf/common/check.h"
#include "surf/nn/serialize.h"

namespace surf::rl {

namespace {
constexpr uint32_t kReplayFileVersion = 2;  // 2: the bonus column (written only when there is one)
}

ReplayBuffer::ReplayBuffer(int obs_dim, int action_dim, int64_t capacity, bool with_bonus)
    : obs_dim_(obs_dim), action_dim_(action_dim), capacity_(capacity), with_bonus_(with_bonus) {
  require(obs_dim > 0 && action_dim > 0,
          str("ReplayBuffer: dims must be > 0, got obs ", obs_dim, " action ", action_dim));
  require(capacity > 0, str("ReplayBuffer: capacity must be > 0, got ", capacity));
  obs_.resize(capacity, obs_dim);
  action_.resize(capacity, action_dim);
  reward_.resize(capacity, 1);
  next_obs_.resize(capacity, obs_dim);
  not_done_.resize(capacity, 1);
  not_done_no_max_.resize(capacity, 1);
  if (with_bonus_) bonus_.resize(capacity, 1);
}

void ReplayBuffer::add(const Eigen::VectorXf& obs, const Eigen::VectorXf& action, float reward,
                       const Eigen::VectorXf& next_obs, bool done, bool done_no_max, float bonus) {
  require(
      obs.size() == obs_dim_ && next_obs.size() == obs_dim_,
      str("ReplayBuffer add: observation size ", obs.size(), "/", next_obs.size(), ", expected ", obs_dim_));
  require(action.size() == action_dim_,
          str("ReplayBuffer add: action size ", action.size(), ", expected ", action_dim_));
  require(obs.allFinite() && action.allFinite() && next_obs.allFinite() && std::isfinite(reward),
          "ReplayBuffer add: transition contains NaN or infinite values");
  require(with_bonus_ ? std::isfinite(bonus) : bonus == 0.0f,
          "ReplayBuffer add: the bonus must be finite, and 0 in a buffer without a bonus column");
  if (with_bonus_) bonus_(next_, 0) = bonus;
  obs_.row(next_) = obs.transpose();
  action_.row(next_) = action.transpose();
  reward_(next_, 0) = reward;
  next_obs_.row(next_) = next_obs.transpose();
  not_done_(next_, 0) = done ? 0.0f : 1.0f;
  not_done_no_max_(next_, 0) = done_no_max ? 0.0f : 1.0f;
  if (++next_ == capacity_) {
    next_ = 0;
    full_ = true;
  }
}

void ReplayBuffer::resize_batch(int64_t n, Batch& out) const {
  out.obs.resize(n, obs_dim_);
  out.action.resize(n, action_dim_);
  out.reward.resize(n, 1);
  out.next_obs.resize(n, obs_dim_);
  out.not_done.resize(n, 1);
  out.not_done_no_max.resize(n, 1);
  out.bonus.resize(with_bonus_ ? n : 0, 1);
}

void ReplayBuffer::copy_row(int64_t j, int64_t i, Batch& out) const {
  out.obs.row(i) = obs_.row(j);
  out.action.row(i) = action_.row(j);
  out.reward(i, 0) = reward_(j, 0);
  out.next_obs.row(i) = next_obs_.row(j);
  out.not_done(i, 0) = not_done_(j, 0);
  out.not_done_no_max(i, 0) = not_done_no_max_(j, 0);
  if (with_bonus_) out.bonus(i, 0) = bonus_(j, 0);
}

void ReplayBuffer::gather(const std::vector<int64_t>& indices, Batch& out) const {
  const int64_t n = static_cast<int64_t>(indices.size());
  resize_batch(n, out);
  for (int64_t i = 0; i < n; ++i) {
    const int64_t j = indices[i];
    require(j >= 0 && j < size(), str("ReplayBuffer gather: index ", j, " outside [0, ", size(), ")"));
    copy_row(j, i, out);
  }
}

void ReplayBuffer::sample(int batch, Rng& rng, Batch& out) const {
  require(size() > 0, "ReplayBuffer sample: the buffer is empty");
  require(batch > 0, str("ReplayBuffer sample: batch must be > 0, got ", batch));
  resize_batch(batch, out);
  for (int i = 0; i < batch; ++i) copy_row(rng.integer(0, size() - 1), i, out);
}

void ReplayBuffer::sample_hybrid(int uniform, int recent, int64_t recent_steps, Rng& rng, Batch& out) const {
  require(uniform >= 0 && recent >= 0 && uniform + recent > 0,
          str("ReplayBuffer sample_hybrid: bad split ", uniform, " + ", recent));
  require(recent_steps > 0 && recent_steps <= size(),
          str("ReplayBuffer sample_hybrid: window of ", recent_steps, " steps in a buffer of ", size()));
  resize_batch(uniform + recent, out);
  for (int i = 0; i < uniform; ++i) copy_row(rng.integer(0, size() - 1), i, out);
  // The window ends at the next write; once the buffer has wrapped it may continue at the end of the storage.
  for (int i = 0; i < recent; ++i) {
    const int64_t back = rng.integer(1, recent_steps);  // 1 = the newest transition
    copy_row((next_ - back + capacity_) % capacity_, uniform + i, out);
  }
}

void ReplayBuffer::relabel(const RewardFunction& f, int chunk) {
  require(chunk > 0, str("ReplayBuffer relabel: chunk must be > 0, got ", chunk));
  Matrix obs, action, reward;
  for (int64_t start = 0; start < size(); start += chunk) {
    const int64_t n = std::min<int64_t>(chunk, size() - start);
    obs = obs_.middleRows(start, n);
    action = action_.middleRows(start, n);
    f(obs, action, reward);
    require(reward.rows() == n && reward.cols() == 1,
            str("ReplayBuffer relabel: reward function returned ", reward.rows(), "x", reward.cols(),
                ", expected ", n, "x1"));
    require(reward.allFinite(), "ReplayBuffer relabel: reward function returned NaN or infinite values");
    reward_.middleRows(start, n) = reward;
  }
}

void ReplayBuffer::relabel_with_bonus(const RewardBonusFunction& f, int chunk) {
  require(with_bonus_, "ReplayBuffer relabel_with_bonus: this buffer has no bonus column");
  require(chunk > 0, str("ReplayBuffer relabel: chunk must be > 0, got ", chunk));
  Matrix obs, action, reward, bonus;
  for (int64_t start = 0; start < size(); start += chunk) {
    const int64_t n = std::min<int64_t>(chunk, size() - start);
    obs = obs_.middleRows(start, n);
    action = action_.middleRows(start, n);
    f(obs, action, reward, bonus);
    require(reward.rows() == n && reward.cols() == 1 && bonus.rows() == n && bonus.cols() == 1,
            str("ReplayBuffer relabel: reward function returned ", reward.rows(), "x", reward.cols(), " and ",
                bonus.rows(), "x", bonus.cols(), ", expected ", n, "x1"));
    require(reward.allFinite() && bonus.allFinite(),
            "ReplayBuffer relabel: reward function returned NaN or infinite values");
    reward_.middleRows(start, n) = reward;
    bonus_.middleRows(start, n) = bonus;
  }
}

void ReplayBuffer::save(const std::string& path) const {
  nn::BinaryWriter out;
  out.u32("obs_dim", obs_dim_);
  out.u32("action_dim", action_dim_);
  out.i64("capacity", capacity_);
  out.i64("next", next_);
  out.u32("full", full_ ? 1 : 0);
  const int64_t n = size();
  out.matrix("obs", obs_.topRows(n));
  out.matrix("action", action_.topRows(n));
  out.matrix("reward", reward_.topRows(n));
  out.matrix("next_obs", next_obs_.topRows(n));
  out.matrix("not_done", not_done_.topRows(n));
  out.matrix("not_done_no_max", not_done_no_max_.topRows(n));
  if (with_bonus_) out.matrix("bonus", bonus_.topRows(n));
  out.save(path, "replay", with_bonus_ ? 2 : 1);
}

void ReplayBuffer::load(const std::string& path) {
  nn::BinaryReader in(path, "replay", kReplayFileVersion);
  const uint32_t obs_dim = in.u32("obs_dim"), action_dim = in.u32("action_dim");
  if (static_cast<int>(obs_dim) != obs_dim_ || static_cast<int>(action_dim) != action_dim_) {
    throw std::runtime_error(str("replay checkpoint '", path, "': dims obs ", obs_dim, " action ", action_dim,
                                 ", this buffer has obs ", obs_dim_, " action ", action_dim_));
  }
  const int64_t capacity = in.i64("capacity"), next = in.i64("next");
  const bool full = in.u32("full") != 0;
  const int64_t n = full ? capacity : next;
  if (capacity <= 0 || next < 0 || next > capacity) {
    throw std::runtime_error(str("replay checkpoint '", path, "': corrupt size fields"));
  }
  if (n > capacity_ || (full && capacity != capacity_)) {
    throw std::runtime_error(str("replay checkpoint '", path, "' holds ", n, " transitions (capacity ",
                                 capacity, "), this buffer's capacity is ", capacity_));
  }
  Matrix obs, action, reward, next_obs, not_done, not_done_no_max;
  in.matrix("obs", obs, n, obs_dim_);
  in.matrix("action", action, n, action_dim_);
  in.matrix("reward", reward, n, 1);
  in.matrix("next_obs", next_obs, n, obs_dim_);
  in.matrix("not_done", not_done, n, 1);
  in.matrix("not_done_no_max", not_done_no_max, n, 1);
  const bool file_bonus = in.kind_version() >= 2;
  if (file_bonus != with_bonus_) {
    throw std::runtime_error(str("replay checkpoint '", path, "' ", file_bonus ? "has" : "has no",
                                 " bonus column (rune.bonus), this buffer ", with_bonus_ ? "has one" : "none"));
  }
  Matrix bonus;
  if (file_bonus) in.matrix("bonus", bonus, n, 1);
  in.expect_end();
  if (file_bonus) bonus_.topRows(n) = bonus;
  obs_.topRows(n) = obs;
  action_.topRows(n) = action;
  reward_.topRows(n) = reward;
  next_obs_.topRows(n) = next_obs;
  not_done_.topRows(n) = not_done;
  not_done_no_max_.topRows(n) = not_done_no_max;
  full_ = full || n == capacity_;
  next_ = full ? next : (n == capacity_ ? 0 : n);
}

}  // namespace surf::rl
