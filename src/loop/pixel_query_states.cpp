#include "surf/loop/pixel_query_states.h"

#include <utility>

#include "experiment_state.h"
#include "surf/common/check.h"
#include "surf/nn/serialize.h"

namespace surf {

namespace {
constexpr const char* kKind = "pixel_query_states";
constexpr uint32_t kVersion = 1;
}  // namespace

PixelQueryStates::PixelQueryStates(size_t keep_episodes) : keep_(keep_episodes) {
  require(keep_episodes >= 1, "PixelQueryStates: keep at least one episode");
}

void PixelQueryStates::record(uint64_t episode, int episode_step, const float* obs, int obs_dim,
                              SimState state_before) {
  Episode& log = episodes_[episode];
  if (static_cast<int>(log.states.size()) != episode_step) log = Episode();
  if (episode_step != 0 && log.states.empty()) {  // begun before a resume that had no saved log
    episodes_.erase(episode);
    return;
  }
  log.states.push_back(std::move(state_before));
  log.obs.insert(log.obs.end(), obs, obs + obs_dim);
  log.obs_dim = obs_dim;
  while (episodes_.size() > keep_) episodes_.erase(episodes_.begin());
}

const PixelQueryStates::Episode* PixelQueryStates::covering(uint64_t episode, int first_step, int steps) const {
  const auto it = episodes_.find(episode);
  if (it == episodes_.end() || first_step < 0) return nullptr;
  return static_cast<int>(it->second.states.size()) >= first_step + steps ? &it->second : nullptr;
}

void PixelQueryStates::save(const std::string& path) const {
  nn::BinaryWriter out;
  out.u64("keep", keep_);
  out.u64("episodes", episodes_.size());
  for (const auto& [id, log] : episodes_) {
    out.u64("episode", id);
    out.i64("obs_dim", log.obs_dim);
    out.floats("obs", log.obs.data(), static_cast<uint64_t>(log.obs.size()));
    out.u64("steps", log.states.size());
    for (const SimState& s : log.states) write_sim_state(out, s);
  }
  out.save(path, kKind, kVersion);
}

void PixelQueryStates::load(const std::string& path) {
  nn::BinaryReader in(path, kKind, kVersion);
  const uint64_t keep = in.u64("keep");
  if (keep != keep_)
    throw std::runtime_error(str(path, ": saved for the latest ", keep, " episodes, this run keeps ", keep_));
  std::map<uint64_t, Episode> episodes;
  const uint64_t count = in.u64("episodes");
  for (uint64_t e = 0; e < count; ++e) {
    const uint64_t id = in.u64("episode");
    Episode log;
    log.obs_dim = static_cast<int>(in.i64("obs_dim"));
    log.obs = in.floats("obs");
    const uint64_t steps = in.u64("steps");
    if (log.obs_dim < 0 || log.obs.size() != steps * static_cast<uint64_t>(log.obs_dim))
      throw std::runtime_error(str(path, ": episode ", id, " has ", log.obs.size(), " observation values for ",
                                   steps, " steps of ", log.obs_dim));
    log.states.reserve(steps);
    for (uint64_t t = 0; t < steps; ++t) log.states.push_back(read_sim_state(in, path));
    episodes.emplace(id, std::move(log));
  }
  in.expect_end();
  if (episodes.size() > keep_) throw std::runtime_error(str(path, ": more episodes than it keeps"));
  episodes_ = std::move(episodes);
}

}  // namespace surf
