// Internal: one oneDNN matmul primitive, created once for a fixed shape and reused (no allocation per call).
#pragma once

#include <cstdint>
#include <string>
#include <unordered_map>

#include <oneapi/dnnl/dnnl.hpp>

#include "surf/nn/mlp.h"

namespace surf::nn::detail {

enum class DType { kF32, kBf16 };

// C[m, n] (+)= op(A)[m, k] * op(B)[k, n] (+ bias[n]), then an optional fused activation. A and B are dense
// row-major; trans_a means A is stored as [k, m], trans_b means B is stored as [n, k]. Bias is fp32.
struct GemmDesc {
  int64_t m = 0, n = 0, k = 0;
  bool trans_a = false;
  bool trans_b = false;
  DType type = DType::kF32;      // element type of A and B (accumulation is always fp32)
  DType dst_type = DType::kF32;  // element type of C (bf16 only without accumulation)
  bool bias = false;
  Activation activation = Activation::kIdentity;
  bool accumulate = false;  // C += product (gradient accumulation)
  int max_threads = 0;      // cap on threads for this product; 0 = the global setting (threading.h)
};

dnnl::engine& cpu_engine();
dnnl::stream& cpu_stream();

// Sets the calling thread's OpenMP team size for one scope (oneDNN plans and runs with omp_get_max_threads()).
class ScopedThreads {
 public:
  explicit ScopedThreads(int threads);
  ~ScopedThreads();
  ScopedThreads(const ScopedThreads&) = delete;
  ScopedThreads& operator=(const ScopedThreads&) = delete;

 private:
  int previous_ = 0, wanted_ = 0;
};

// Threads for a product of `flops` (threading.h): all allowed (capped by max_threads_cap when > 0) for large
// ones, one below the parallel threshold.
int threads_for_flops(double flops, int max_threads_cap);

class Gemm {
 public:
  Gemm() = default;
  explicit Gemm(const GemmDesc& desc);
  bool valid() const { return valid_; }
  void run(const void* a, const void* b, const float* bias, void* c);
  const GemmDesc& desc() const { return desc_; }
  std::string kernel() const;  // oneDNN implementation name, e.g. "brg:avx512_core_bf16"
  int threads() const { return threads_; }

 private:
  GemmDesc desc_;
  bool valid_ = false;
  dnnl::matmul primitive_;
  dnnl::memory a_, b_, bias_, c_;
  std::unordered_map<int, dnnl::memory> args_;
  std::string kernel_;
  int threads_ = 1;  // chosen at creation from the product's size (see threading.h)
};

// float -> bf16 with round-to-nearest-even (vectorised where the CPU has AVX512-BF16).
void to_bf16(const float* src, uint16_t* dst, int64_t count);

}  // namespace surf::nn::detail
