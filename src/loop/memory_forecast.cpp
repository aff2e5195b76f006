#include "surf/loop/memory_forecast.h"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "surf/common/check.h"
#include "surf/loop/experiment.h"
#include "surf/render/pixel_env.h"
#include "surf/rl/frame_replay.h"

namespace surf {
namespace {

std::string gigabytes(size_t bytes) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f GB", static_cast<double>(bytes) / 1e9);
  return text;
}

}  // namespace

ReplayMemoryForecast forecast_frame_replay(const Experiment& experiment) {
  if (!experiment.pixels()) throw std::logic_error("forecast_frame_replay: not a pixel run");
  const ExperimentConfig& c = experiment.config();
  ReplayMemoryForecast f;
  f.bytes_per_entry = rl::FrameReplay::bytes_per_entry(/*RGB*/ 3, c.pixels.size, c.pixels.size,
                                                       experiment.pixel_env()->action_dim());
  f.entries_now = std::min(experiment.step_count(), c.pixels.replay_capacity);
  f.entries_at_end = std::min(c.steps, c.pixels.replay_capacity);
  return f;
}

size_t available_memory_bytes(const std::string& meminfo) {
  std::ifstream in(meminfo);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("MemAvailable:", 0) != 0) continue;
    std::istringstream fields(line.substr(13));
    size_t kilobytes = 0;
    std::string unit;
    if (fields >> kilobytes >> unit && unit == "kB") return kilobytes * 1024;
    return 0;
  }
  return 0;
}

std::string replay_memory_warning(const ReplayMemoryForecast& f, size_t available, size_t margin) {
  const size_t growth = f.growth_bytes();
  if (available == 0 || growth + margin <= available) return "";
  return str("warning: the frame replay grows by ", gigabytes(growth), " to its last step (", f.bytes_per_entry,
             " B per agent step, ", f.entries_now, " -> ", f.entries_at_end,
             " entries), and with ≈ ", gigabytes(margin), " for the networks that exceeds the ", gigabytes(available),
             " available now: the kernel may kill the run before its end (checkpoints let it resume; run it alone, "
             "or lower pixels.replay_capacity)");
}

}  // namespace surf
