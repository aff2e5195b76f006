#include "surf/reward/episode_store.h"

#include <cmath>

#include "surf/common/check.h"
#include "surf/common/fnv1a.h"
#include "surf/nn/serialize.h"

namespace surf::reward {

namespace {
constexpr uint32_t kEpisodeStoreVersion = 2;  // 2: the evicted-episode count
}

EpisodeStore::EpisodeStore(int obs_dim, int action_dim, int max_episodes)
    : obs_dim_(obs_dim), action_dim_(action_dim), max_episodes_(max_episodes) {
  require(obs_dim > 0 && action_dim > 0,
          str("episode store: obs_dim and action_dim must be > 0, got ", obs_dim, ", ", action_dim));
  require(max_episodes > 0, str("episode store: max_episodes must be > 0, got ", max_episodes));
}

int EpisodeStore::episode_length(int i) const {
  require(i >= 0 && i < num_episodes(), str("episode store: episode ", i, " out of range"));
  return static_cast<int>(episodes_[i].rewards.size());
}

void EpisodeStore::add(const Eigen::Ref<const Eigen::VectorXf>& obs, const Eigen::Ref<const Eigen::VectorXf>& action,
                       float true_reward, bool done) {
  require(obs.size() == obs_dim_, str("episode store: obs has ", obs.size(), " values, expected ", obs_dim_));
  require(action.size() == action_dim_,
          str("episode store: action has ", action.size(), " values, expected ", action_dim_));
  require(obs.allFinite() && action.allFinite() && std::isfinite(true_reward),
          "episode store: obs, action or reward is NaN / infinite");
  current_.features.insert(current_.features.end(), obs.data(), obs.data() + obs_dim_);
  current_.features.insert(current_.features.end(), action.data(), action.data() + action_dim_);
  current_.rewards.push_back(true_reward);
  if (!done) return;
  episodes_.push_back(std::move(current_));
  current_ = Episode{};
  while (num_episodes() > max_episodes_) {
    episodes_.pop_front();
    ++evicted_;
  }
}

void EpisodeStore::cut(const Episode& episode, int start, int length, Matrix& features, int64_t row,
                       Matrix& rewards, int pair) const {
  const int dim = feature_dim();
  for (int t = 0; t < length; ++t) {
    const float* src = episode.features.data() + int64_t(start + t) * dim;
    std::copy(src, src + dim, features.row(row + t).data());
    rewards(pair, t) = episode.rewards[start + t];
  }
}

int EpisodeStore::sampleable_episodes(int length) const {
  int count = 0;
  for (const auto& episode : episodes_) count += static_cast<int>(episode.rewards.size()) > length ? 1 : 0;
  return count;
}

SegmentPairs EpisodeStore::sample_pairs(int n, int length, Rng& rng) const {
  require(n >= 0, str("episode store: cannot sample ", n, " pairs"));
  require(length > 0, str("episode store: segment length must be > 0, got ", length));
  require(num_episodes() > 0, "episode store: no complete episode to sample queries from");
  // Short episodes stay stored (their steps are real) but cannot hold a segment. Without any, eligible[k] == k
  // and the draws are exactly the reference's.
  std::vector<int> eligible;
  eligible.reserve(episodes_.size());
  for (int k = 0; k < num_episodes(); ++k)
    if (static_cast<int>(episodes_[k].rewards.size()) > length) eligible.push_back(k);
  require(!eligible.empty(), str("episode store: none of the ", num_episodes(), " complete episodes is long enough",
                                 " for segments of ", length, " (needs >= ", length + 1, " steps)"));
  const int count = static_cast<int>(eligible.size());
  SegmentPairs out(n, length, feature_dim());
  out.origins.resize(n);
  // Reference order: all draws for the second segments first, then for the first; episodes, then offsets.
  for (int which = 1; which >= 0; --which) {
    std::vector<int> chosen(n);
    for (int i = 0; i < n; ++i) chosen[i] = eligible[static_cast<size_t>(rng.integer(0, count - 1))];
    Matrix& features = which == 1 ? out.second : out.first;
    Matrix& rewards = which == 1 ? out.reward_second : out.reward_first;
    for (int i = 0; i < n; ++i) {
      const Episode& episode = episodes_[chosen[i]];
      const int steps = static_cast<int>(episode.rewards.size());
      const int start = static_cast<int>(rng.integer(0, steps - length - 1));  // T - L itself is never drawn
      cut(episode, start, length, features, int64_t(i) * length, rewards, i);
      PairOrigin& origin = out.origins[i];
      (which == 1 ? origin.episode_second : origin.episode_first) = evicted_ + chosen[i];
      (which == 1 ? origin.start_second : origin.start_first) = start;
    }
  }
  return out;
}

Matrix EpisodeStore::episode_features(int i) const {
  const int steps = episode_length(i);  // checks i
  return Eigen::Map<const Matrix>(episodes_[i].features.data(), steps, feature_dim());
}

SegmentPairs EpisodeStore::cut_pairs(const std::vector<PairOrigin>& origins, int length) const {
  require(length > 0, str("episode store: segment length must be > 0, got ", length));
  const int n = static_cast<int>(origins.size());
  SegmentPairs out(n, length, feature_dim());
  out.origins = origins;
  for (int i = 0; i < n; ++i)
    for (int which = 0; which < 2; ++which) {
      const int64_t number = which == 0 ? origins[i].episode_first : origins[i].episode_second;
      const int64_t start = which == 0 ? origins[i].start_first : origins[i].start_second;
      const int64_t k = number - evicted_;
      require(k >= 0 && k < num_episodes(), str("episode store: episode ", number, " is not stored (episodes ",
                                                evicted_, " .. ", evicted_ + num_episodes() - 1, " are)"));
      const Episode& episode = episodes_[static_cast<size_t>(k)];
      require(start >= 0 && start + length <= static_cast<int64_t>(episode.rewards.size()),
              str("episode store: a segment of ", length, " steps at ", start, " does not fit episode ", number,
                  " of ", episode.rewards.size(), " steps"));
      cut(episode, static_cast<int>(start), length, which == 0 ? out.first : out.second, int64_t(i) * length,
          which == 0 ? out.reward_first : out.reward_second, i);
    }
  return out;
}

uint64_t EpisodeStore::content_hash() const {
  const int64_t dims[3] = {obs_dim_, action_dim_, static_cast<int64_t>(episodes_.size())};
  uint64_t h = fnv1a(dims, sizeof(dims));
  for (const auto& e : episodes_) {
    const int64_t steps = static_cast<int64_t>(e.rewards.size());
    h = fnv1a(&steps, sizeof(steps), h);
    h = fnv1a(e.features.data(), e.features.size() * sizeof(float), h);
    h = fnv1a(e.rewards.data(), e.rewards.size() * sizeof(float), h);
  }
  return h;
}

void EpisodeStore::save(const std::string& path) const {
  nn::BinaryWriter out;
  out.i64("obs_dim", obs_dim_);
  out.i64("action_dim", action_dim_);
  out.i64("max_episodes", max_episodes_);
  out.i64("evicted", evicted_);
  out.u64("episodes", episodes_.size() + 1);  // the in-progress one last
  auto write_episode = [&](const Episode& e) {
    out.floats("features", e.features.data(), e.features.size());
    out.floats("rewards", e.rewards.data(), e.rewards.size());
  };
  for (const auto& e : episodes_) write_episode(e);
  write_episode(current_);
  out.save(path, "episode_store", kEpisodeStoreVersion);
}

void EpisodeStore::load(const std::string& path) {
  nn::BinaryReader in(path, "episode_store", kEpisodeStoreVersion);
  const int64_t obs_dim = in.i64("obs_dim"), action_dim = in.i64("action_dim");
  require(obs_dim == obs_dim_ && action_dim == action_dim_,
          str("episode store file ", path, " has obs/action dims ", obs_dim, "/", action_dim, ", this store ",
              obs_dim_, "/", action_dim_));
  in.i64("max_episodes");
  int64_t evicted = in.kind_version() >= 2 ? in.i64("evicted") : 0;  // version 1 did not count evictions
  const uint64_t count = in.u64("episodes");
  require(count >= 1, str("episode store file ", path, ": no in-progress episode record"));
  std::deque<Episode> episodes;
  Episode current;
  for (uint64_t k = 0; k < count; ++k) {
    Episode e;
    e.features = in.floats("features");
    e.rewards = in.floats("rewards");
    require(e.features.size() == e.rewards.size() * size_t(feature_dim()),
            str("episode store file ", path, ": episode ", k, " has inconsistent sizes"));
    if (k + 1 < count) {
      episodes.push_back(std::move(e));
    } else {
      current = std::move(e);
    }
  }
  in.expect_end();
  while (static_cast<int>(episodes.size()) > max_episodes_) {
    episodes.pop_front();
    ++evicted;
  }
  episodes_ = std::move(episodes);
  evicted_ = evicted;
  current_ = std::move(current);
}

}  // namespace surf::reward
