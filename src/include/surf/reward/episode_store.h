// The reward learner's store of recent complete episodes (spec §2, §3.1): per step obs‖action and the true
// reward; query candidates are cut from it. The in-progress episode is never sampled.
#pragma once

#include <deque>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "surf/common/rng.h"
#include "surf/reward/segment_pairs.h"

namespace surf::reward {

class EpisodeStore {
 public:
  // Keeps the last `max_episodes` complete episodes (reference: 100), FIFO.
  EpisodeStore(int obs_dim, int action_dim, int max_episodes = 100);

  int obs_dim() const { return obs_dim_; }
  int action_dim() const { return action_dim_; }
  int feature_dim() const { return obs_dim_ + action_dim_; }
  int max_episodes() const { return max_episodes_; }
  int num_episodes() const { return static_cast<int>(episodes_.size()); }  // complete ones
  int in_progress_steps() const { return static_cast<int>(current_.rewards.size()); }
  // Length of complete episode i (0 = oldest).
  int episode_length(int i) const;
  // Complete episodes dropped so far (FIFO): stored episode i is the store's episode number evicted() + i.
  int64_t evicted() const { return evicted_; }

  // Appends one step; `done` closes the episode (the step is its last one). Throws on wrong sizes / NaN.
  void add(const Eigen::Ref<const Eigen::VectorXf>& obs, const Eigen::Ref<const Eigen::VectorXf>& action,
           float true_reward, bool done);

  // Complete episodes a segment of `length` can be cut from (T >= L + 1 steps).
  int sampleable_episodes(int length) const;

  // Candidate generation get_queries(n, L) exactly as the reference: for the SECOND segments then the FIRST,
  // n episode indices uniformly with replacement, then n start offsets uniform in {0 .. T - L - 1}.
  // Episodes shorter than L + 1 steps (a physics divergence ends an episode early) are left out of the draw;
  // with none of them stored the draws are the reference's. The result's origins name the episode number (see
  // evicted()) and start of every segment. Throws if no complete episode has L + 1 steps.
  SegmentPairs sample_pairs(int n, int length, Rng& rng) const;

  // Every step of complete episode i (0 = oldest) as rows obs‖action, [steps, feature_dim].
  Matrix episode_features(int i) const;
  // The pairs `origins` name (episode numbers as sample_pairs gives them), cut again with features, true
  // rewards and origins. Throws if an episode is not stored (evicted or not complete yet) or a segment of
  // `length` does not fit in it.
  SegmentPairs cut_pairs(const std::vector<PairOrigin>& origins, int length) const;

  // FNV-1a over the dimensions and every complete episode's length, features and rewards, oldest first (not the
  // in-progress episode, the capacity or the eviction count): equal stores hash equally whatever file version
  // they were read from. E.g. the label-efficiency benchmark's journal is valid only for the same episodes.
  uint64_t content_hash() const;

  // Versioned checkpoint (kind "episode_store"); load() checks dimensions against this store.
  void save(const std::string& path) const;
  void load(const std::string& path);

 private:
  struct Episode {
    std::vector<float> features;  // steps x feature_dim
    std::vector<float> rewards;
  };
  void cut(const Episode& episode, int start, int length, Matrix& features, int64_t row, Matrix& rewards,
           int pair) const;

  int obs_dim_;
  int action_dim_;
  int max_episodes_;
  std::deque<Episode> episodes_;
  Episode current_;
  int64_t evicted_ = 0;
};

}  // namespace surf::reward
