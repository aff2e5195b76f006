#include "surf/rl/parallel_pair.h"

namespace surf::rl {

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
    pending_ = true;
    busy_ = true;
  }
  wake_.notify_one();
}

std::exception_ptr ParallelPair::finish() {
  std::unique_lock<std::mutex> lock(mutex_);
  done_.wait(lock, [this] { return !busy_; });
  return error_;
}

void ParallelPair::loop() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (true) {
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
    busy_ = false;
    done_.notify_one();
  }
}

}  // namespace surf::rl
