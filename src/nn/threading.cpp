#include "surf/nn/threading.h"

#include <dlfcn.h>

#include <atomic>
#include <cstdlib>
#include <thread>

#include "surf/common/check.h"

namespace surf::nn {
namespace {

int initial_threads() {
  if (const char* env = std::getenv("SURF_NN_THREADS")) {
    const int value = std::atoi(env);
    if (value > 0) return value;
  }
  return std::max(1u, std::thread::hardware_concurrency());
}

double initial_min_flops() {
  if (const char* env = std::getenv("SURF_NN_PARALLEL_MIN_MFLOP")) {
    const double value = std::atof(env);
    if (value >= 0) return value * 1e6;
  }
  return 256e6;
}

std::atomic<int>& threads() {
  static std::atomic<int> value{initial_threads()};
  return value;
}

std::atomic<double>& min_flops() {
  static std::atomic<double> value{initial_min_flops()};
  return value;
}

}  // namespace

void set_max_threads(int n) {
  require(n > 0, str("set_max_threads: need at least one thread, got ", n));
  threads() = n;
}
int max_threads() { return threads(); }

void set_parallel_min_flops(double flops) {
  require(flops >= 0, str("set_parallel_min_flops: must be >= 0, got ", flops));
  min_flops() = flops;
}
double parallel_min_flops() { return min_flops(); }

}  // namespace surf::nn
