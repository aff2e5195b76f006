#include "surf/rl/frame_replay.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <utility>

#include "surf/common/check.h"
#include "surf/common/fnv1a.h"
#include "surf/nn/serialize.h"

namespace surf::rl {
namespace {

constexpr uint32_t kFrameReplayFileVersion = 1;

template <typename T>
size_t allocated(const std::vector<T>& v) {
  return v.capacity() * sizeof(T);
}

}  // namespace

size_t FrameReplay::bytes_per_entry(int channels, int height, int width, int action_dim) {
  return static_cast<size_t>(channels) * height * width + 4 * static_cast<size_t>(action_dim) + 12;
}

FrameReplay::FrameReplay(const FrameReplayConfig& c) : config_(c) {
  require(c.channels >= 1 && c.height >= 1 && c.width >= 1,
          str("FrameReplay: frame size must be >= 1, got ", c.channels, "x", c.height, "x", c.width));
  require(c.action_dim >= 1, str("FrameReplay: action_dim must be >= 1, got ", c.action_dim));
  require(c.frame_stack >= 1, str("FrameReplay: frame_stack must be >= 1, got ", c.frame_stack));
  require(c.n_step >= 1, str("FrameReplay: n_step must be >= 1, got ", c.n_step));
  require(c.gamma >= 0.0 && c.gamma <= 1.0, str("FrameReplay: gamma must be within [0, 1], got ", c.gamma));
  require(c.capacity >= 1, str("FrameReplay: capacity must be >= 1 transition, got ", c.capacity));
  require(c.episode_length_hint >= 0,
          str("FrameReplay: episode_length_hint must be >= 0, got ", c.episode_length_hint));
  frame_bytes_ = static_cast<size_t>(c.channels) * c.height * c.width;
}

void FrameReplay::start_episode(const std::uint8_t* frame) {
  if (open_) throw std::logic_error("FrameReplay: start_episode() while an episode is open (end_episode() first)");
  require(frame != nullptr, "FrameReplay: start_episode() without a frame");
  Episode e;
  e.id = next_id_;
  // Reserve the expected length up front: growing a vector by doubling would hold up to twice the frames.
  const size_t entries = static_cast<size_t>(config_.episode_length_hint) + 1;
  e.frames.reserve(entries * frame_bytes_);
  e.action.reserve(entries * config_.action_dim);
  e.reward.reserve(entries);
  e.true_reward.reserve(entries);
  e.discount.reserve(entries);
  e.frames.insert(e.frames.end(), frame, frame + frame_bytes_);
  e.action.resize(config_.action_dim, 0.0f);
  e.reward.push_back(0.0f);
  e.true_reward.push_back(0.0f);
  e.discount.push_back(1.0f);
  episodes_.push_back(std::move(e));
  ++next_id_;
  open_ = true;
}

void FrameReplay::add(const std::uint8_t* frame, const Eigen::Ref<const Eigen::VectorXf>& action, float reward,
                      float true_reward, float discount) {
  if (!open_) throw std::logic_error("FrameReplay: add() without an open episode (start_episode() first)");
  require(frame != nullptr, "FrameReplay: add() without a frame");
  require(action.size() == config_.action_dim,
          str("FrameReplay: action has ", action.size(), " entries, expected ", config_.action_dim));
  require(action.allFinite(), "FrameReplay: action has NaN or infinite entries");
  require(std::isfinite(reward) && std::isfinite(true_reward) && std::isfinite(discount),
          str("FrameReplay: non-finite reward ", reward, ", true reward ", true_reward, " or discount ", discount));
  Episode& e = episodes_.back();
  require(e.steps() + 1 <= config_.capacity,
          str("FrameReplay: the open episode would hold ", e.steps() + 1, " steps, more than the capacity ",
              config_.capacity));
  e.frames.insert(e.frames.end(), frame, frame + frame_bytes_);
  e.action.insert(e.action.end(), action.data(), action.data() + action.size());
  e.reward.push_back(reward);
  e.true_reward.push_back(true_reward);
  e.discount.push_back(discount);
  ++steps_;
  evict();
}

void FrameReplay::evict() {
  // Only complete episodes go; the open one is at the back and add() keeps it within the capacity.
  while (steps_ > config_.capacity && episodes_.size() > 1) {
    steps_ -= episodes_.front().steps();
    episodes_.pop_front();
  }
}

void FrameReplay::end_episode() {
  if (!open_) throw std::logic_error("FrameReplay: end_episode() without an open episode");
  Episode& e = episodes_.back();
  // An episode ended early (divergence) gives back the unused part of its reservation.
  if (e.frames.capacity() > e.frames.size()) {
    e.frames.shrink_to_fit();
    e.action.shrink_to_fit();
    e.reward.shrink_to_fit();
    e.true_reward.shrink_to_fit();
    e.discount.shrink_to_fit();
  }
  e.complete = true;
  open_ = false;
}

int64_t FrameReplay::frames() const { return steps_ + static_cast<int64_t>(episodes_.size()); }

size_t FrameReplay::memory_bytes() const {
  size_t bytes = 0;
  for (const Episode& e : episodes_)
    bytes += allocated(e.frames) + allocated(e.action) + allocated(e.reward) + allocated(e.true_reward) +
             allocated(e.discount);
  return bytes;
}

void FrameReplay::stack(size_t e, int j, std::uint8_t* out) const {
  require(e < episodes_.size(), str("FrameReplay: episode position ", e, " of ", episodes_.size()));
  const Episode& ep = episodes_[e];
  require(j >= 0 && j <= ep.steps(), str("FrameReplay: entry ", j, " outside 0..", ep.steps()));
  const int k = config_.frame_stack;
  for (int i = 0; i < k; ++i) {
    const int entry = std::max(0, j - k + 1 + i);  // left-padded with the reset frame
    std::memcpy(out + i * frame_bytes_, ep.frames.data() + entry * frame_bytes_, frame_bytes_);
  }
}

void FrameReplay::check_sampleable(size_t e, int t) const {
  require(e < episodes_.size(), str("FrameReplay: episode position ", e, " of ", episodes_.size()));
  const Episode& ep = episodes_[e];
  require(ep.complete, str("FrameReplay: episode ", ep.id, " is still open"));
  require(t >= 1 && t <= ep.steps() - config_.n_step + 1,
          str("FrameReplay: t = ", t, " outside 1..", ep.steps() - config_.n_step + 1, " of episode ", ep.id,
              " (", ep.steps(), " steps, n_step ", config_.n_step, ")"));
}

void FrameReplay::fill_row(size_t e, int t, int row, FrameBatch& out) const {
  const Episode& ep = episodes_[e];
  const size_t stack_bytes = frame_bytes_ * config_.frame_stack;
  stack(e, t - 1, out.obs.data() + row * stack_bytes);
  stack(e, t + config_.n_step - 1, out.next_obs.data() + row * stack_bytes);
  for (int a = 0; a < config_.action_dim; ++a) out.action(row, a) = ep.action[t * config_.action_dim + a];
  double ret = 0.0, true_ret = 0.0, discount = 1.0;
  for (int i = 0; i < config_.n_step; ++i) {
    ret += discount * ep.reward[t + i];
    true_ret += discount * ep.true_reward[t + i];
    discount *= ep.discount[t + i] * config_.gamma;
  }
  out.reward(row, 0) = static_cast<float>(ret);
  out.true_reward(row, 0) = static_cast<float>(true_ret);
  out.discount(row, 0) = static_cast<float>(discount);
  out.episode_id[row] = ep.id;
  out.t[row] = t;
}

void FrameReplay::gather(const std::vector<std::pair<size_t, int>>& at, FrameBatch& out) const {
  for (const auto& [e, t] : at) check_sampleable(e, t);
  const int n = static_cast<int>(at.size());
  const size_t stack_bytes = frame_bytes_ * config_.frame_stack;
  out.size = n;
  out.obs.resize(n * stack_bytes);
  out.next_obs.resize(n * stack_bytes);
  out.action.resize(n, config_.action_dim);
  out.reward.resize(n, 1);
  out.true_reward.resize(n, 1);
  out.discount.resize(n, 1);
  out.episode_id.resize(n);
  out.t.resize(n);
  for (int row = 0; row < n; ++row) fill_row(at[row].first, at[row].second, row, out);
}

std::vector<size_t> FrameReplay::sampleable_episodes() const {
  std::vector<size_t> eligible;
  for (size_t e = 0; e < episodes_.size(); ++e)
    if (episodes_[e].complete && episodes_[e].steps() >= config_.n_step) eligible.push_back(e);
  if (eligible.empty())
    throw std::logic_error(str("FrameReplay: no complete episode with >= ", config_.n_step, " steps to sample"));
  return eligible;
}

void FrameReplay::draw(const std::vector<size_t>& from, size_t first, int count, Rng& rng,
                       std::vector<std::pair<size_t, int>>& at) const {
  const int64_t n = static_cast<int64_t>(from.size() - first);
  for (int i = 0; i < count; ++i) {
    const size_t e = from[first + static_cast<size_t>(rng.integer(0, n - 1))];
    const int t = static_cast<int>(rng.integer(1, episodes_[e].steps() - config_.n_step + 1));
    at.emplace_back(e, t);
  }
}

void FrameReplay::sample(int batch, Rng& rng, FrameBatch& out) const {
  require(batch >= 1, str("FrameReplay: batch must be >= 1, got ", batch));
  const std::vector<size_t> eligible = sampleable_episodes();
  std::vector<std::pair<size_t, int>> at;
  at.reserve(batch);
  draw(eligible, 0, batch, rng, at);
  gather(at, out);
}

void FrameReplay::sample_hybrid(int uniform, int recent, int recent_episodes, Rng& rng, FrameBatch& out) const {
  require(uniform >= 0 && recent >= 0 && uniform + recent >= 1,
          str("FrameReplay sample_hybrid: bad split ", uniform, " + ", recent));
  require(recent_episodes >= 1, str("FrameReplay sample_hybrid: recent_episodes must be >= 1, got ", recent_episodes));
  const std::vector<size_t> eligible = sampleable_episodes();
  const size_t newest = eligible.size() - std::min(eligible.size(), static_cast<size_t>(recent_episodes));
  std::vector<std::pair<size_t, int>> at;
  at.reserve(uniform + recent);
  draw(eligible, 0, uniform, rng, at);       // QPA: floor(B (1 - omega)) rows from the whole buffer
  draw(eligible, newest, recent, rng, at);   // then floor(B omega) rows from the latest n complete episodes
  gather(at, out);
}

void FrameReplay::relabel(const FrameRewardFunction& f, int chunk) {
  require(chunk >= 1, str("FrameReplay relabel: chunk must be >= 1, got ", chunk));
  require(static_cast<bool>(f), "FrameReplay relabel: no reward function");
  const size_t stack_bytes = frame_bytes_ * config_.frame_stack;
  std::vector<std::uint8_t> stacks(static_cast<size_t>(chunk) * stack_bytes);
  Matrix action(chunk, config_.action_dim), reward;
  std::vector<std::pair<size_t, int>> where;
  where.reserve(chunk);
  auto flush = [&] {
    const int n = static_cast<int>(where.size());
    if (n == 0) return;
    Matrix a = action.topRows(n);
    f(stacks.data(), n, a, reward);
    require(reward.rows() == n && reward.cols() == 1,
            str("FrameReplay relabel: reward function returned ", reward.rows(), "x", reward.cols(), ", expected ",
                n, "x1"));
    require(reward.allFinite(), "FrameReplay relabel: reward function returned NaN or infinite values");
    for (int i = 0; i < n; ++i) episodes_[where[i].first].reward[where[i].second] = reward(i, 0);
    where.clear();
  };
  for (size_t e = 0; e < episodes_.size(); ++e) {
    const Episode& ep = episodes_[e];
    for (int t = 1; t <= ep.steps(); ++t) {
      const int row = static_cast<int>(where.size());
      stack(e, t - 1, stacks.data() + row * stack_bytes);  // what the agent saw when it chose action t
      for (int a = 0; a < config_.action_dim; ++a) action(row, a) = ep.action[t * config_.action_dim + a];
      where.emplace_back(e, t);
      if (static_cast<int>(where.size()) == chunk) flush();
    }
  }
  flush();
}

std::string FrameReplay::frames_file(const std::string& path, size_t k) { return str(path, ".frames", k); }

void FrameReplay::save(const std::string& path) const {
  // Frames go to files of a few episodes each, so that saving (and loading) holds at most one such file's
  // payload in memory besides the buffer; a single framed file would need the buffer's size again.
  const size_t per_file = kEpisodesPerFramesFile;
  const size_t files = (episodes_.size() + per_file - 1) / per_file;
  for (size_t k = 0; k < files; ++k) {
    nn::BinaryWriter out;
    const size_t first = k * per_file, last = std::min(episodes_.size(), first + per_file);
    out.u64("episodes", last - first);
    for (size_t i = first; i < last; ++i) {
      const Episode& e = episodes_[i];
      out.u64("id", e.id);
      out.u64("steps", static_cast<uint64_t>(e.steps()));
      out.bytes("frames", std::string(reinterpret_cast<const char*>(e.frames.data()), e.frames.size()));
    }
    out.save(frames_file(path, k), "frame_replay_frames", kFrameReplayFileVersion);
  }
  // The index last: a complete index names frames files that are all written.
  nn::BinaryWriter out;
  out.u32("channels", config_.channels);
  out.u32("height", config_.height);
  out.u32("width", config_.width);
  out.u32("action_dim", config_.action_dim);
  out.u32("frame_stack", config_.frame_stack);
  out.u64("next_id", next_id_);
  out.u32("open", open_ ? 1 : 0);
  out.u64("episodes", episodes_.size());
  out.u64("frames_files", files);
  out.u64("episodes_per_file", per_file);
  for (const Episode& e : episodes_) {
    out.u64("id", e.id);
    out.u32("complete", e.complete ? 1 : 0);
    out.u64("steps", static_cast<uint64_t>(e.steps()));
    // Ties each frames file to this index: a stale or foreign frames file is refused on load.
    out.u64("frames_fnv1a", fnv1a(e.frames.data(), e.frames.size()));
    out.floats("action", e.action.data(), e.action.size());
    out.floats("reward", e.reward.data(), e.reward.size());
    out.floats("true_reward", e.true_reward.data(), e.true_reward.size());
    out.floats("discount", e.discount.data(), e.discount.size());
  }
  out.save(path, "frame_replay", kFrameReplayFileVersion);
  // Frames files left by an earlier, larger save to the same path belong to no index any more.
  for (size_t k = files; std::remove(frames_file(path, k).c_str()) == 0; ++k) {
  }
}

void FrameReplay::load(const std::string& path) {
  nn::BinaryReader in(path, "frame_replay", kFrameReplayFileVersion);
  auto fail = [&](const std::string& what) {
    throw std::runtime_error(str("frame replay checkpoint '", path, "': ", what));
  };
  const uint32_t channels = in.u32("channels"), height = in.u32("height"), width = in.u32("width");
  const uint32_t action_dim = in.u32("action_dim"), frame_stack = in.u32("frame_stack");
  if (static_cast<int>(channels) != config_.channels || static_cast<int>(height) != config_.height ||
      static_cast<int>(width) != config_.width || static_cast<int>(action_dim) != config_.action_dim ||
      static_cast<int>(frame_stack) != config_.frame_stack) {
    fail(str("frames ", channels, "x", height, "x", width, ", action_dim ", action_dim, ", frame_stack ",
             frame_stack, "; this buffer has frames ", config_.channels, "x", config_.height, "x", config_.width,
             ", action_dim ", config_.action_dim, ", frame_stack ", config_.frame_stack));
  }
  const uint64_t next_id = in.u64("next_id");
  const bool open = in.u32("open") != 0;
  const uint64_t count = in.u64("episodes");
  const uint64_t files = in.u64("frames_files"), per_file = in.u64("episodes_per_file");
  if (open && count == 0) fail("an open episode is flagged but no episode is stored");
  if (per_file == 0 || files != (count + per_file - 1) / per_file)
    fail(str(files, " frames files for ", count, " episodes at ", per_file, " per file"));
  std::deque<Episode> episodes;
  std::vector<uint64_t> checksums;
  int64_t steps = 0;
  for (uint64_t i = 0; i < count; ++i) {
    Episode e;
    e.id = in.u64("id");
    e.complete = in.u32("complete") != 0;
    const uint64_t t = in.u64("steps");
    if (t > static_cast<uint64_t>(config_.capacity))
      fail(str("episode ", e.id, " has ", t, " steps, more than this buffer's capacity ", config_.capacity));
    if (e.complete != (!open || i + 1 < count)) fail(str("episode ", e.id, ": only the last episode may be open"));
    if ((i > 0 && e.id <= episodes.back().id) || e.id >= next_id) fail(str("episode ids out of order at ", e.id));
    checksums.push_back(in.u64("frames_fnv1a"));
    e.action.resize((t + 1) * config_.action_dim);
    in.floats("action", e.action.data(), e.action.size());
    for (auto* column : {&e.reward, &e.true_reward, &e.discount}) column->resize(t + 1);
    in.floats("reward", e.reward.data(), t + 1);
    in.floats("true_reward", e.true_reward.data(), t + 1);
    in.floats("discount", e.discount.data(), t + 1);
    steps += static_cast<int64_t>(t);
    episodes.push_back(std::move(e));
  }
  in.expect_end();
  if (steps > config_.capacity)
    fail(str("holds ", steps, " transitions, this buffer's capacity is ", config_.capacity));

  for (uint64_t k = 0; k < files; ++k) {
    const std::string name = frames_file(path, k);
    nn::BinaryReader frames_in(name, "frame_replay_frames", kFrameReplayFileVersion);
    const uint64_t first = k * per_file, last = std::min<uint64_t>(count, first + per_file);
    if (frames_in.u64("episodes") != last - first) fail(str("'", name, "' holds other episodes than the index"));
    for (uint64_t i = first; i < last; ++i) {
      Episode& e = episodes[i];
      const uint64_t id = frames_in.u64("id"), t = frames_in.u64("steps");
      if (id != e.id || t != static_cast<uint64_t>(e.steps()))
        fail(str("'", name, "' has episode ", id, " of ", t, " steps where the index has episode ", e.id, " of ",
                 e.steps(), " steps (a frames file of another save)"));
      const std::string frames = frames_in.bytes("frames");
      if (frames.size() != (t + 1) * frame_bytes_ || fnv1a(frames.data(), frames.size()) != checksums[i])
        fail(str("'", name, "': the frames of episode ", id, " are not the ones the index was saved with"));
      e.frames.assign(frames.begin(), frames.end());
    }
    frames_in.expect_end();
  }
  if (open) {
    // The open episode continues: give it the usual reservation again.
    Episode& e = episodes.back();
    const size_t entries = std::max<size_t>(config_.episode_length_hint, e.steps()) + 1;
    e.frames.reserve(entries * frame_bytes_);
    e.action.reserve(entries * config_.action_dim);
    for (auto* column : {&e.reward, &e.true_reward, &e.discount}) column->reserve(entries);
  }
  episodes_ = std::move(episodes);
  steps_ = steps;
  next_id_ = next_id;
  open_ = open;
}

}  // namespace surf::rl
