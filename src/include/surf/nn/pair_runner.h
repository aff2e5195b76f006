// Something that runs two independent jobs and returns when both are done, possibly at the same time on two
// threads (rl::ParallelPair is one). Mlp::backward uses it to run a layer's weight-gradient and
// input-gradient products side by side.
#pragma once

namespace surf::nn {

// A non-owning, non-allocating reference to a callable (it must outlive the call).
struct JobRef {
  void (*call)(void*) = nullptr;
  void* context = nullptr;
  void operator()() const { call(context); }
  template <typename F>
  static JobRef to(F& f) {
    return {[](void* c) { (*static_cast<F*>(c))(); }, &f};
  }
};

class PairRunner {
 public:
  virtual ~PairRunner() = default;
  // Runs both; returns when both are done; rethrows an exception of either.
  virtual void run_pair(JobRef first, JobRef second) = 0;
};

}  // namespace surf::nn
