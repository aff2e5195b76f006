#include "surf/loop/pixel_preferences.h"

#include "surf/reward/pixel_qpa_loss.h"

#include <algorithm>
#include <numeric>

#include "surf/common/check.h"

namespace surf {
namespace {

// Position in replay.episodes() of the episode with this id (ids increase along the deque).
size_t position_of(const rl::FrameReplay& replay, uint64_t id) {
  const auto& episodes = replay.episodes();
  const auto it = std::lower_bound(episodes.begin(), episodes.end(), id,
                                   [](const rl::FrameReplay::Episode& e, uint64_t v) { return e.id < v; });
  if (it == episodes.end() || it->id != id)
    throw std::runtime_error(str("pixel query: episode ", id, " is no longer in the frame replay"));
  return static_cast<size_t>(it - episodes.begin());
}

}  // namespace

std::vector<PixelPair> sample_pixel_pairs(const rl::FrameReplay& replay, int n, const PixelQuerySpec& spec,
                                          Rng& rng) {
  require(spec.label_steps >= 1 && spec.shift >= 0 && spec.recent_episodes >= 1, "pixel query: bad spec");
  const int length = spec.stored_steps();
  std::vector<size_t> pool;  // the latest complete episodes long enough for a segment, newest first
  const auto& episodes = replay.episodes();
  for (size_t e = episodes.size(); e-- > 0 && static_cast<int>(pool.size()) < spec.recent_episodes;)
    if (episodes[e].complete && episodes[e].steps() - (length + 2) + 1 >= 1) pool.push_back(e);
  if (pool.empty())
    throw std::logic_error(str("pixel query: no complete episode of at least ", length + 2, " steps"));
  std::vector<PixelPair> pairs(n);
  auto draw = [&](PixelSegment& s) {
    const auto& ep = episodes[pool[static_cast<size_t>(rng.integer(0, static_cast<int64_t>(pool.size()) - 1))]];
    s.episode_id = ep.id;
    s.start = static_cast<int>(rng.integer(1, ep.steps() - (length + 2) + 1));
  };
  for (PixelPair& p : pairs) {
    draw(p.first);
    draw(p.second);
  }
  return pairs;
}

void label_pixel_pairs(const rl::FrameReplay& replay, const PixelQuerySpec& spec, std::vector<PixelPair>& pairs) {
  auto central_sum = [&](const PixelSegment& s) {
    const auto& ep = replay.episodes()[position_of(replay, s.episode_id)];
    double sum = 0.0;
    for (int i = 0; i < spec.label_steps; ++i) sum += ep.true_reward[s.start + spec.shift + i];
    return sum;
  };
  for (PixelPair& p : pairs) p.label = central_sum(p.first) < central_sum(p.second) ? 1 : 0;
}

void gather_pixel_pairs(const rl::FrameReplay& replay, const PixelQuerySpec& spec,
                        const std::vector<PixelPair>& pairs, reward::PixelSegmentPairs& out) {
  const int length = spec.stored_steps(), da = replay.config().action_dim;
  const size_t stack_bytes = replay.frame_bytes() * replay.config().frame_stack;
  const int64_t rows = static_cast<int64_t>(pairs.size()) * length;
  out.pairs = static_cast<int>(pairs.size());
  out.length = length;
  out.first_stacks.resize(rows * stack_bytes);
  out.second_stacks.resize(rows * stack_bytes);
  out.first_actions.resize(rows, da);
  out.second_actions.resize(rows, da);
  out.labels.clear();
  for (size_t p = 0; p < pairs.size(); ++p) {
    for (int s = 0; s < 2; ++s) {
      const PixelSegment& seg = s == 0 ? pairs[p].first : pairs[p].second;
      const size_t e = position_of(replay, seg.episode_id);
      const auto& ep = replay.episodes()[e];
      auto& stacks = s == 0 ? out.first_stacks : out.second_stacks;
      nn::Matrix& actions = s == 0 ? out.first_actions : out.second_actions;
      for (int i = 0; i < length; ++i) {
        const int64_t row = static_cast<int64_t>(p) * length + i;
        const int t = seg.start + i;
        replay.stack(e, t - 1, stacks.data() + row * stack_bytes);  // the stack the action was taken on
        for (int a = 0; a < da; ++a) actions(row, a) = ep.action[static_cast<size_t>(t) * da + a];
      }
    }
    out.labels.push_back(pairs[p].label);
  }
}

PebblePixelStats train_pebble_pixel(reward::PixelRewardModel& model, const rl::FrameReplay& replay,
                                    const PixelQuerySpec& spec, const std::vector<PixelPair>& labelled,
                                    int max_passes, int batch, double stop_accuracy, Rng& rng,
                                    const reward::QpaCropConfig* crops) {
  require(!labelled.empty() && max_passes >= 1 && batch >= 1, "train_pebble_pixel: no pairs, passes or batch");
  // The model sums r̂ over every stored step; the labels judge the central H: the same steps only without a shift.
  require(spec.shift == 0, "train_pebble_pixel: PEBBLE-pixel segments have no shift (time_shift 0)");
  for (const PixelPair& p : labelled) require(p.label == 0 || p.label == 1, "train_pebble_pixel: unlabelled pair");
  PebblePixelStats stats;
  std::vector<size_t> order(labelled.size());
  std::vector<PixelPair> chunk;
  reward::PixelSegmentPairs input;
  for (int pass = 0; pass < max_passes; ++pass) {
    std::iota(order.begin(), order.end(), size_t{0});
    std::shuffle(order.begin(), order.end(), rng.engine());
    double correct = 0.0, loss = 0.0;
    for (size_t begin = 0; begin < order.size(); begin += batch) {
      const size_t end = std::min(order.size(), begin + batch);
      chunk.clear();
      for (size_t i = begin; i < end; ++i) chunk.push_back(labelled[order[i]]);
      gather_pixel_pairs(replay, spec, chunk, input);
      const reward::PixelRewardStats s =
          crops ? reward::pixel_qpa_train_step(model, input, *crops, rng) : model.train_step(input);
      correct += s.accuracy * static_cast<double>(chunk.size());
      loss += s.loss * static_cast<double>(chunk.size());
    }
    stats.passes = pass + 1;
    stats.accuracy = correct / static_cast<double>(labelled.size());
    stats.loss = loss / static_cast<double>(labelled.size());
    if (stats.accuracy > stop_accuracy) break;
  }
  return stats;
}

void relabel_with_pixel_model(reward::PixelRewardModel& model, rl::FrameReplay& replay, int chunk) {
  replay.relabel([&model](const std::uint8_t* stacks, int, const nn::Matrix& action,
                          nn::Matrix& reward) { model.predict(stacks, action, reward); },
                 chunk);
}

}  // namespace surf
