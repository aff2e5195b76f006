#include "surf/rl/replay_buffer.h"

#include <algorithm>

#include "surf/common/check.h"
#include "surf/nn/serialize.h"

namespace surf::rl {

namespace {
constexpr uint32_t kReplayFileVersion = 1;
}

ReplayBuffer::ReplayBuffer(int obs_dim, int action_dim, int64_t capacity)
    : obs_dim_(obs_dim), action_dim_(action_dim), capacity_(capacity) {
  require(obs_dim > 0 && action_dim > 0,
          str("ReplayBuffer: dims must be > 0, got obs ", obs_dim, " action ", action_dim));
  require(capacity > 0, str("ReplayBuffer: capacity must be > 0, got ", capacity));
  obs_.resize(capacity, obs_dim);
  action_.resize(capacity, action_dim);
  reward_.resize(capacity, 1);
  next_obs_.resize(capacity, obs_dim);
  not_done_.resize(capacity, 1);
  not_done_no_max_.resize(capacity, 1);
}

void ReplayBuffer::add(const Eigen::VectorXf& obs, const Eigen::VectorXf& action, float reward,
                       const Eigen::VectorXf& next_obs, bool done, bool done_no_max) {
  require(
      obs.size() == obs_dim_ && next_obs.size() == obs_dim_,
      str("ReplayBuffer add: observation size ", obs.size(), "/", next_obs.size(), ", expected ", obs_dim_));
  require(action.size() == action_dim_,
          str("ReplayBuffer add: action size ", action.size(), ", expected ", action_dim_));
  require(obs.allFinite() && action.allFinite() && next_obs.allFinite() && std::isfinite(reward),
          "ReplayBuffer add: transition contains NaN or infinite values");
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

void ReplayBuffer::gather(const std::vector<int64_t>& indices, Batch& out) const {
  const int64_t n = static_cast<int64_t>(indices.size());
  out.obs.resize(n, obs_dim_);
  out.action.resize(n, action_dim_);
  out.reward.resize(n, 1);
  out.next_obs.resize(n, obs_dim_);
  out.not_done.resize(n, 1);
  out.not_done_no_max.resize(n, 1);
  for (int64_t i = 0; i < n; ++i) {
    const int64_t j = indices[i];
    require(j >= 0 && j < size(), str("ReplayBuffer gather: index ", j, " outside [0, ", size(), ")"));
    out.obs.row(i) = obs_.row(j);
    out.action.row(i) = action_.row(j);
    out.reward(i, 0) = reward_(j, 0);
    out.next_obs.row(i) = next_obs_.row(j);
    out.not_done(i, 0) = not_done_(j, 0);
    out.not_done_no_max(i, 0) = not_done_no_max_(j, 0);
  }
}

void ReplayBuffer::sample(int batch, Rng& rng, Batch& out) const {
  require(size() > 0, "ReplayBuffer sample: the buffer is empty");
  require(batch > 0, str("ReplayBuffer sample: batch must be > 0, got ", batch));
  out.obs.resize(batch, obs_dim_);
  out.action.resize(batch, action_dim_);
  out.reward.resize(batch, 1);
  out.next_obs.resize(batch, obs_dim_);
  out.not_done.resize(batch, 1);
  out.not_done_no_max.resize(batch, 1);
  for (int i = 0; i < batch; ++i) {
    const int64_t j = rng.integer(0, size() - 1);
    out.obs.row(i) = obs_.row(j);
    out.action.row(i) = action_.row(j);
    out.reward(i, 0) = reward_(j, 0);
    out.next_obs.row(i) = next_obs_.row(j);
    out.not_done(i, 0) = not_done_(j, 0);
    out.not_done_no_max(i, 0) = not_done_no_max_(j, 0);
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
  out.save(path, "replay", kReplayFileVersion);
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
  in.expect_end();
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
