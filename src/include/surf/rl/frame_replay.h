// Episodic replay of pixel observations (spec/pixels.md §3; docs/rendering.md "Pixel observations and the frame
// replay"). Each frame is stored ONCE, as uint8 C x H x W; observation stacks are assembled when sampled.
//
// An episode of T agent steps holds T + 1 entries. Entry 0 is the reset frame (action 0, rewards 0, discount 1);
// entry t (1 <= t <= T) is the frame after action t, that action, the model's reward r̂ for it, the true reward
// and the env discount. The stack "ending at entry j" is frames j-k+1 .. j (k = frame_stack), with indices below 0
// replaced by 0: exactly the stack the pixel task showed at entry j (its reset frame repeated at the start).
//
// A sample at t (uniform episode among the complete ones, then t ~ U{1 .. T-n+1}):
//   obs      = stack ending at entry t-1            (frames t-k .. t-1)
//   action   = action t
//   reward   = Σ_{i<n} γ^i (Π_{j<i} d_{t+j}) r̂_{t+i}  (= Σ γ^i r̂_{t+i} for the DMC tasks, whose d are 1)
//   discount = γ^n Π_{i<n} d_{t+i}                 (= γ^n)
//   next_obs = stack ending at entry t+n-1          (frames t+n-k .. t+n-1)
// so it never crosses an episode boundary, and an episode still being written is never sampled.
//
// Memory: per entry frame_bytes + 4 * action_dim + 12 bytes (three floats), i.e. 21,168 + 4 * da + 12 at
// 3x84x84: 21,204 B for walker and cheetah (da 6), 21,228 B for the quadruped (da 12); plus one extra entry per
// episode (its reset frame: 501 entries per 500 steps) and about 200 bytes per episode of bookkeeping, so
// 21,246 B per agent step (walker). At capacity: 100k steps 2.12 GB, 500k steps (a 1M-frame run) 10.6 GB,
// 1M steps 21.2 GB (docs/rendering.md).
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <deque>
#include <functional>
#include <string>
#include <vector>

#include "surf/common/rng.h"
#include "surf/nn/tensor.h"

namespace surf::rl {

using nn::Matrix;

struct FrameReplayConfig {
  int channels = 3;
  int height = 84;
  int width = 84;
  int action_dim = 0;             // required, >= 1
  int frame_stack = 3;            // k, frames per observation
  int n_step = 1;                 // n (DrQ-v2: walker 1, cheetah and quadruped 3)
  double gamma = 0.99;            // γ
  int64_t capacity = 1'000'000;   // transitions (agent steps) kept; the oldest complete episodes go first
  int episode_length_hint = 500;  // agent steps reserved per new episode (no reallocation up to this length)
};

// A sampled minibatch. obs and next_obs are [size, k*C, H, W] uint8, row-major; the rest are [size, ...].
struct FrameBatch {
  int size = 0;
  std::vector<std::uint8_t> obs, next_obs;
  Matrix action;       // [size, action_dim]
  Matrix reward;       // [size, 1] n-step return of the model reward r̂ (what the agent trains on)
  Matrix true_reward;  // [size, 1] the same n-step return of the true reward (true-reward baselines, logs)
  Matrix discount;     // [size, 1] γ^n times the env discounts
  std::vector<uint64_t> episode_id;  // where each row came from (FrameReplay::Episode::id)
  std::vector<int> t;                // its t (the action's entry)
};

// Rewrites model rewards: `stacks` holds n stacks of k*C*H*W bytes (the stack before each action), `action`
// is [n, action_dim]; the function writes reward [n, 1] (resize it).
using FrameRewardFunction =
    std::function<void(const std::uint8_t* stacks, int n, const Matrix& action, Matrix& reward)>;

class FrameReplay {
 public:
  // One stored episode (read-only view for the reward model's queries and for tests).
  struct Episode {
    uint64_t id = 0;  // counts episodes since the buffer was made; survives eviction and save/load
    bool complete = false;
    std::vector<std::uint8_t> frames;  // (T+1) * frame_bytes
    std::vector<float> action;         // (T+1) * action_dim, entry 0 zeros
    std::vector<float> reward, true_reward, discount;  // T+1 each, entry 0: 0, 0, 1
    int steps() const { return static_cast<int>(reward.size()) - 1; }  // T
  };

  // Throws std::invalid_argument for sizes < 1, n_step < 1, gamma outside [0, 1] or capacity < 1.
  explicit FrameReplay(const FrameReplayConfig& config);

  // Opens an episode with its reset frame (frame_bytes() bytes). Throws std::logic_error while one is open.
  void start_episode(const std::uint8_t* frame);
  // Appends entry t of the open episode: the frame after `action`, r̂, the true reward, the env discount.
  // Evicts the oldest complete episodes while more than capacity() transitions are stored. Throws
  // std::logic_error without an open episode, std::invalid_argument for a wrong action size, non-finite
  // values, or when the open episode alone would exceed the capacity.
  void add(const std::uint8_t* frame, const Eigen::Ref<const Eigen::VectorXf>& action, float reward,
           float true_reward, float discount = 1.0f);
  // Closes the open episode; from now on it can be sampled. Throws std::logic_error without an open one.
  void end_episode();
  bool episode_open() const { return open_; }

  // `batch` samples with replacement. Throws std::logic_error when no complete episode has >= n_step steps.
  void sample(int batch, Rng& rng, FrameBatch& out) const;
  // QPA's hybrid replay from pixels (docs/pixels.md): `uniform` rows as sample() draws them, then `recent` rows
  // drawn the same way among the latest min(recent_episodes, sampleable) complete episodes only. With equal
  // episode lengths (DMC) this is the state buffer's window [idx - n T, idx). Throws std::invalid_argument for a
  // bad split or recent_episodes < 1, std::logic_error as sample().
  void sample_hybrid(int uniform, int recent, int recent_episodes, Rng& rng, FrameBatch& out) const;
  // The samples at (episode position in episodes(), t) pairs, t in 1 .. T-n+1 of a complete episode.
  void gather(const std::vector<std::pair<size_t, int>>& at, FrameBatch& out) const;
  // Writes the stack ending at entry j of episode position e (k * frame_bytes() bytes) to `out`.
  void stack(size_t e, int j, std::uint8_t* out) const;

  // Recomputes the model reward of every stored step (complete and open episodes; entries 0 stay 0) from the
  // stack before its action and the action, `chunk` steps per call. Throws std::invalid_argument for a
  // result of the wrong shape or with non-finite values (rewards already written in earlier chunks stay).
  void relabel(const FrameRewardFunction& f, int chunk = 64);

  const FrameReplayConfig& config() const { return config_; }
  size_t frame_bytes() const { return frame_bytes_; }
  int64_t capacity() const { return config_.capacity; }
  // Transitions (agent steps) stored, in all episodes including the open one.
  int64_t size() const { return steps_; }
  // Frames stored: size() plus one reset frame per episode.
  int64_t frames() const;
  const std::deque<Episode>& episodes() const { return episodes_; }
  size_t complete_episodes() const { return open_ ? episodes_.size() - 1 : episodes_.size(); }
  // Bytes the stored entries occupy (frames, actions, the three float columns), as allocated.
  size_t memory_bytes() const;
  // Bytes per stored entry: frame_bytes + 4 * action_dim + 12.
  static size_t bytes_per_entry(int channels, int height, int width, int action_dim);

  // Versioned checkpoint (nn/serialize) of every episode, the open one included: the index file `path`
  // ("frame_replay": settings, actions, rewards, discounts, a checksum per episode's frames) and the frames in
  // frames_file(path, 0 ..) ("frame_replay_frames", kEpisodesPerFramesFile episodes each), so that saving and
  // loading need only one such file's size of extra memory (about 85 MB at 3x84x84), not the buffer's again.
  void save(const std::string& path) const;
  // Requires the same frame geometry, action_dim and frame_stack, and that the stored transitions fit this
  // buffer's capacity; n_step and gamma are this buffer's (sampling settings, not data). Throws
  // std::runtime_error naming the file and the mismatch (also for a missing frames file or one of another
  // save); the buffer is unchanged on any error.
  void load(const std::string& path);
  static std::string frames_file(const std::string& path, size_t k);  // path + ".frames<k>"
  static constexpr size_t kEpisodesPerFramesFile = 8;

 private:
  // Positions of the complete episodes with >= n_step steps, oldest first (std::logic_error when none).
  std::vector<size_t> sampleable_episodes() const;
  // `count` (episode, t) draws: an episode uniform among from[first ..], then t ~ U{1 .. T - n + 1}.
  void draw(const std::vector<size_t>& from, size_t first, int count, Rng& rng,
            std::vector<std::pair<size_t, int>>& at) const;
  void evict();
  void check_sampleable(size_t e, int t) const;
  void fill_row(size_t e, int t, int row, FrameBatch& out) const;

  FrameReplayConfig config_;
  size_t frame_bytes_ = 0;
  std::deque<Episode> episodes_;
  int64_t steps_ = 0;
  uint64_t next_id_ = 0;
  bool open_ = false;
};

}  // namespace surf::rl
