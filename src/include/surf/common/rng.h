// The project's seeded random source: one type everywhere, so a seed fixes every draw of a run.
#pragma once

#include <cstdint>
#include <random>

namespace surf {

// A 64-bit Mersenne twister with the few draws the algorithms need. Deterministic across runs and machines
// for a given seed and libstdc++ (the distributions are libstdc++'s).
class Rng {
 public:
  explicit Rng(uint64_t seed = 0) : engine_(seed) {}

  // Uniform real in [lo, hi).
  double uniform(double lo = 0.0, double hi = 1.0) { return std::uniform_real_distribution<double>(lo, hi)(engine_); }
  // Standard normal scaled: N(mean, stddev^2).
  double normal(double mean = 0.0, double stddev = 1.0) {
    return std::normal_distribution<double>(mean, stddev)(engine_);
  }
  // Uniform integer in [lo, hi] (both inclusive). Requires lo <= hi.
  int64_t integer(int64_t lo, int64_t hi) { return std::uniform_int_distribution<int64_t>(lo, hi)(engine_); }
  // A fresh seed for a child generator (e.g. one per ensemble member), so components do not share a stream.
  uint64_t split() { return engine_(); }

  std::mt19937_64& engine() { return engine_; }

 private:
  std::mt19937_64 engine_;
};

}  // namespace surf
