// Timing for the benchmarks: wall and process-CPU clocks, and the best / median of repeated calls. On a shared
// machine the CPU time of single-threaded work estimates its uncontended time better than the wall clock.
#pragma once

#include <algorithm>
#include <chrono>
#include <ctime>
#include <functional>
#include <vector>

namespace surf::bench {

inline double now_ms() {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// CPU time of the whole process (all threads), ms.
inline double cpu_ms() {
  timespec t;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return t.tv_sec * 1e3 + t.tv_nsec * 1e-6;
}

// Best (minimum) and median wall time and median CPU time of `reps` timed calls after `warmup` untimed ones, ms.
struct Timing {
  double best, median, cpu_median;
};

inline Timing time_it(int warmup, int reps, const std::function<void()>& f) {
  for (int i = 0; i < warmup; ++i) f();
  std::vector<double> wall, cpu;
  for (int i = 0; i < reps; ++i) {
    const double start = now_ms(), cpu_start = cpu_ms();
    f();
    wall.push_back(now_ms() - start);
    cpu.push_back(cpu_ms() - cpu_start);
  }
  std::sort(wall.begin(), wall.end());
  std::sort(cpu.begin(), cpu.end());
  return {wall.front(), wall[wall.size() / 2], cpu[cpu.size() / 2]};
}

}  // namespace surf::bench
