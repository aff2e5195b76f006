// Whether a pixel run's frame replay will still fit in memory at the run's end. The replay grows by one 84x84
// frame and its columns per agent step (≈ 21 kB, ≈ 10.6 GB at 500k steps), so a run that starts next to another
// can meet the kernel's OOM killer days later, without a checkpoint since the last one. surf_run warns at the
// start (and at each resume) when the growth still to come exceeds the memory available now.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace surf {

class Experiment;

struct ReplayMemoryForecast {
  int64_t entries_now = 0, entries_at_end = 0;  // transitions stored now and at the last step (capacity-bound)
  size_t bytes_per_entry = 0;
  size_t growth_bytes() const {
    return static_cast<size_t>(entries_at_end - entries_now) * bytes_per_entry;
  }
};

// The forecast of a pixel run (throws std::logic_error for a state run, whose replay is allocated at the start).
ReplayMemoryForecast forecast_frame_replay(const Experiment& experiment);

// MemAvailable from a /proc/meminfo-format file, in bytes; 0 when the file or the line is missing.
size_t available_memory_bytes(const std::string& meminfo = "/proc/meminfo");

// The warning to print, or "" when the growth fits in `available` minus `margin` (for the networks and their
// activations, measured at 2-3 GB for a pixel SURF run) or `available` is unknown (0).
std::string replay_memory_warning(const ReplayMemoryForecast& forecast, size_t available,
                                  size_t margin = size_t{3} << 30);

}  // namespace surf
