// Runs two independent jobs at once: the first on the calling thread, the second on one persistent worker.
// Both sides spin for a few tens of microseconds before sleeping on the condition variable: the SAC update
// hands the worker jobs every 0.1-3 ms, and a sleeping worker on a busy machine was measured to start its job
// only after the calling thread had finished its own (no overlap at all).
// The SAC agent uses it for its two critics (one thread per net is faster on 2 cores than splitting every
// product of both nets across both cores, and has far fewer synchronisation points).
#pragma once

#include <atomic>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <thread>
#include <type_traits>

#include "surf/nn/pair_runner.h"

namespace surf::rl {

class ParallelPair : public nn::PairRunner {
 public:
  ParallelPair();
  ~ParallelPair() override;
  ParallelPair(const ParallelPair&) = delete;
  ParallelPair& operator=(const ParallelPair&) = delete;

  // Runs first() here and second() on the worker, returns when both are done; an exception from either is
  // rethrown here (the first one's wins). Not re-entrant. No allocation per call.
  template <typename First, typename Second>
  void run(First&& first, Second&& second) {
    Job job{[](void* f) { (*static_cast<std::remove_reference_t<Second>*>(f))(); }, &second};
    start(job);
    std::exception_ptr first_error;
    try {
      first();
    } catch (...) {
      first_error = std::current_exception();
    }
    std::exception_ptr second_error = finish();
    if (first_error) std::rethrow_exception(first_error);
    if (second_error) std::rethrow_exception(second_error);
  }
  void run_pair(nn::JobRef first, nn::JobRef second) override { run(first, second); }

 private:
  struct Job {
    void (*call)(void*) = nullptr;
    void* target = nullptr;
  };
  void start(const Job& job);
  std::exception_ptr finish();
  void loop();

  std::mutex mutex_;
  std::condition_variable wake_, done_;
  Job job_;
  // Written under mutex_; atomic so the short spins in loop() and finish() may read them without it.
  std::atomic<bool> pending_{false}, busy_{false}, stop_{false};
  std::exception_ptr error_;
  std::thread worker_;
};

}  // namespace surf::rl
