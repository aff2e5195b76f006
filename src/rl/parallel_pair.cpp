#include "surf/rl/parallel_pair.h"

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

namespace surf::rl {

namespace {

// About 30-60 us of pause instructions: longer than the gaps between the jobs of one SAC update, short
// against the time between updates.
constexpr int kSpinIterations = 1000;

inline void cpu_relax() {
#if defined(__x86_64__) || defined(__i386__)
  _mm_pause();
#endif
}

// Spins until `flag` equals `value` or the spin budget is spent; true when it does.
bool spin_until(const std::atomic<bool>& flag, bool value) {
  for (int i = 0; i < kSpinIterations; ++i) {
    if (flag.load(std::memory_order_acquire) == value) return true;
    cpu_relax();
  }
  return flag.load(std::memory_order_acquire) == value;
}

}  // namespace

ParallelPair::ParallelPair() : worker_([this] { loop(); }) {}

ParallelPair::~ParallelPair() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_one();
  worker_.join();
}

void ParallelPair::start(const Job& job) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    job_ = job;
    error_ = nullptr;
    busy_ = true;
    pending_.store(true, std::memory_order_release);
  }
  wake_.notify_one();
}

std::exception_ptr ParallelPair::finish() {
  spin_until(busy_, false);
  std::unique_lock<std::mutex> lock(mutex_);
  done_.wait(lock, [this] { return !busy_; });
  return error_;
}

void ParallelPair::loop() {
  while (true) {
    spin_until(pending_, true);
    std::unique_lock<std::mutex> lock(mutex_);
    wake_.wait(lock, [this] { return pending_ || stop_; });
    if (stop_) return;
    pending_ = false;
    const Job job = job_;
    lock.unlock();
    std::exception_ptr error;
    try {
      job.call(job.target);
    } catch (...) {
      error = std::current_exception();
    }
    lock.lock();
    error_ = error;
    busy_.store(false, std::memory_order_release);
    lock.unlock();
    done_.notify_one();
  }
}

}  // namespace surf::rl
