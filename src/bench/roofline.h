// The two halves of a roofline figure, shared by the benchmarks: the matmul peak measured in the same run
// (oneDNN, square products) and the FLOP a network's passes execute, counted from the shapes.
#pragma once

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <vector>

#include "nn/gemm.h"
#include "surf/nn/mlp.h"
#include "surf/nn/threading.h"

namespace surf::bench {

// Best rate (GFLOP/s) of `reps` runs of one n x n x n product after one warm-up, at the current thread
// setting; prints the kernel oneDNN chose.
inline double matmul_peak(nn::Precision precision, int64_t n, int reps) {
  nn::detail::GemmDesc d;
  d.m = d.n = d.k = n;
  d.type = precision == nn::Precision::kBf16 ? nn::detail::DType::kBf16 : nn::detail::DType::kF32;
  nn::detail::Gemm gemm(d);
  const size_t elements = static_cast<size_t>(n * n);
  std::vector<float> a(elements, 0.5f), b(elements, 0.25f), c(elements);
  std::vector<uint16_t> a16(elements), b16(elements);
  nn::detail::to_bf16(a.data(), a16.data(), elements);
  nn::detail::to_bf16(b.data(), b16.data(), elements);
  const bool bf16 = d.type == nn::detail::DType::kBf16;
  const void* pa = bf16 ? static_cast<const void*>(a16.data()) : a.data();
  const void* pb = bf16 ? static_cast<const void*>(b16.data()) : b.data();
  std::printf("  %s %ldx%ldx%ld kernel %s\n", nn::to_string(precision).c_str(), n, n, n, gemm.kernel().c_str());
  gemm.run(pa, pb, nullptr, c.data());
  double best = 1e30;
  for (int i = 0; i < reps; ++i) {
    const auto start = std::chrono::steady_clock::now();
    gemm.run(pa, pb, nullptr, c.data());
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  return 2.0 * n * n * n / best / 1e9;
}

// FLOP of one forward (2 i o per sample), backward with parameter and input gradients (4 i o), and the
// variants the implementation actually runs (parameters only: no first-layer input product; input only: 2 i
// o).
struct NetFlops {
  double forward, backward_all, backward_params, backward_input;
};
inline NetFlops net_flops(const nn::MlpSpec& spec, int64_t batch) {
  const double macs = static_cast<double>(spec.macs_per_sample()) * batch;
  const double first =
      static_cast<double>(spec.input_dim) * (spec.hidden.empty() ? spec.output_dim : spec.hidden[0]) * batch;
  return {2 * macs, 4 * macs, 4 * macs - 2 * first, 2 * macs};
}

// The three products of one Linear layer of a training step, as the nets run them.
enum class LayerProduct { kForward, kWeightGrad, kInputGrad };
inline const char* to_string(LayerProduct p) {
  return p == LayerProduct::kForward ? "forward" : p == LayerProduct::kWeightGrad ? "weight_grad" : "input_grad";
}

// Median rate (GFLOP/s) of one layer product (batch x in -> out) alone, on exactly `threads` threads:
// forward Y = X W^T + b with ReLU, weight gradient dW += dZ^T X, input gradient dX = dZ W.
inline double layer_product_rate(nn::Precision precision, LayerProduct kind, int64_t batch, int64_t in,
                                 int64_t out, int threads, int reps) {
  nn::detail::GemmDesc d;
  d.type = precision == nn::Precision::kBf16 ? nn::detail::DType::kBf16 : nn::detail::DType::kF32;
  d.max_threads = threads;
  if (kind == LayerProduct::kForward) {
    d.m = batch, d.n = out, d.k = in, d.trans_b = true, d.bias = true, d.activation = nn::Activation::kRelu;
  } else if (kind == LayerProduct::kWeightGrad) {
    d.m = out, d.n = in, d.k = batch, d.trans_a = true, d.accumulate = true;
  } else {
    d.m = batch, d.n = in, d.k = out;
  }
  const double saved_min = nn::parallel_min_flops();
  const int saved_threads = nn::max_threads();
  nn::set_max_threads(std::max(saved_threads, threads));
  nn::set_parallel_min_flops(threads > 1 ? 0.0 : 1e30);  // exactly `threads`, whatever the product's size
  nn::detail::Gemm gemm(d);
  nn::set_parallel_min_flops(saved_min);
  nn::set_max_threads(saved_threads);
  std::vector<float> a(static_cast<size_t>(d.m * d.k), 0.01f), b(static_cast<size_t>(d.k * d.n), 0.02f),
      c(static_cast<size_t>(d.m * d.n), 0.0f), bias(static_cast<size_t>(d.n), 0.0f);
  std::vector<uint16_t> a16(a.size()), b16(b.size());
  nn::detail::to_bf16(a.data(), a16.data(), static_cast<int64_t>(a.size()));
  nn::detail::to_bf16(b.data(), b16.data(), static_cast<int64_t>(b.size()));
  const bool bf16 = d.type == nn::detail::DType::kBf16;
  const void* pa = bf16 ? static_cast<const void*>(a16.data()) : a.data();
  const void* pb = bf16 ? static_cast<const void*>(b16.data()) : b.data();
  gemm.run(pa, pb, bias.data(), c.data());
  std::vector<double> times;
  for (int i = 0; i < reps; ++i) {
    const auto start = std::chrono::steady_clock::now();
    gemm.run(pa, pb, bias.data(), c.data());
    times.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  std::sort(times.begin(), times.end());
  return 2.0 * d.m * d.n * d.k / times[times.size() / 2] / 1e9;
}

}  // namespace surf::bench
