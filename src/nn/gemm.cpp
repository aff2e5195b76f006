#include "gemm.h"

#include <algorithm>
#include <cstring>

#if defined(__AVX512BF16__) && defined(__AVX512F__)
#include <immintrin.h>
#endif

#include <dlfcn.h>

#include "surf/common/check.h"
#include "surf/nn/threading.h"

namespace surf::nn::detail {

using dnnl::memory;

dnnl::engine& cpu_engine() {
  static dnnl::engine engine(dnnl::engine::kind::cpu, 0);
  return engine;
}

dnnl::stream& cpu_stream() {
  // One stream per calling thread: oneDNN streams must not be shared between threads that execute at once.
  thread_local dnnl::stream stream(cpu_engine());
  return stream;
}

namespace {

memory::desc plain_desc(int64_t rows, int64_t cols, bool transposed, DType type) {
  const memory::data_type dt = type == DType::kBf16 ? memory::data_type::bf16 : memory::data_type::f32;
  // Logical [rows, cols]; stored row-major as [rows, cols] or, transposed, as [cols, rows].
  const memory::dims strides = transposed ? memory::dims{1, rows} : memory::dims{cols, 1};
  return memory::desc({rows, cols}, dt, strides);
}

// The OpenMP runtime's thread-count controls, looked up at run time: libgomp is loaded by libdnnl, and
// linking it directly would tie the build to one OpenMP implementation.
struct OpenMp {
  void (*set_num_threads)(int) = nullptr;
  int (*get_max_threads)() = nullptr;
  OpenMp() {
    set_num_threads = reinterpret_cast<void (*)(int)>(dlsym(RTLD_DEFAULT, "omp_set_num_threads"));
    get_max_threads = reinterpret_cast<int (*)()>(dlsym(RTLD_DEFAULT, "omp_get_max_threads"));
  }
};

const OpenMp& openmp() {
  static const OpenMp api;
  return api;
}

}  // namespace

ScopedThreads::ScopedThreads(int threads) {
  const OpenMp& omp = openmp();
  if (omp.set_num_threads && omp.get_max_threads) {
    previous_ = omp.get_max_threads();
    if (previous_ != threads) omp.set_num_threads(threads);
  }
  wanted_ = threads;
}

ScopedThreads::~ScopedThreads() {
  if (previous_ > 0 && previous_ != wanted_) openmp().set_num_threads(previous_);
}

int threads_for_flops(double flops, int max_threads_cap) {
  const int cap = max_threads_cap > 0 ? std::min(max_threads_cap, max_threads()) : max_threads();
  return flops >= parallel_min_flops() ? cap : 1;
}

Gemm::Gemm(const GemmDesc& desc) : desc_(desc) {
  require(desc.m > 0 && desc.n > 0 && desc.k > 0,
          str("gemm: non-positive shape m=", desc.m, " n=", desc.n, " k=", desc.k));
  const double flops =
      2.0 * static_cast<double>(desc.m) * static_cast<double>(desc.n) * static_cast<double>(desc.k);
  threads_ = threads_for_flops(flops, desc.max_threads);
  ScopedThreads scope(threads_);
  const memory::desc a_md = plain_desc(desc.m, desc.k, desc.trans_a, desc.type);
  const memory::desc b_md = plain_desc(desc.k, desc.n, desc.trans_b, desc.type);
  require(!(desc.accumulate && desc.dst_type == DType::kBf16), "gemm: bf16 output cannot accumulate");
  const memory::desc c_md = plain_desc(desc.m, desc.n, false, desc.dst_type);
  const memory::desc bias_md = plain_desc(1, desc.n, false, DType::kF32);

  dnnl::post_ops ops;
  if (desc.accumulate) ops.append_sum(1.0f);
  switch (desc.activation) {
    case Activation::kIdentity:
      break;
    case Activation::kRelu:
      ops.append_eltwise(1.0f, dnnl::algorithm::eltwise_relu, 0.0f, 0.0f);
      break;
    case Activation::kLeakyRelu:
      ops.append_eltwise(1.0f, dnnl::algorithm::eltwise_relu, 0.01f, 0.0f);
      break;
    case Activation::kTanh:
      ops.append_eltwise(1.0f, dnnl::algorithm::eltwise_tanh, 0.0f, 0.0f);
      break;
  }
  dnnl::primitive_attr attr;
  attr.set_post_ops(ops);
  const dnnl::matmul::desc md =
      desc.bias ? dnnl::matmul::desc(a_md, b_md, bias_md, c_md) : dnnl::matmul::desc(a_md, b_md, c_md);
  const dnnl::matmul::primitive_desc pd(md, attr, cpu_engine());
  kernel_ = pd.impl_info_str();
  primitive_ = dnnl::matmul(pd);
  a_ = memory(a_md, cpu_engine(), DNNL_MEMORY_NONE);
  b_ = memory(b_md, cpu_engine(), DNNL_MEMORY_NONE);
  c_ = memory(c_md, cpu_engine(), DNNL_MEMORY_NONE);
  args_ = {{DNNL_ARG_SRC, a_}, {DNNL_ARG_WEIGHTS, b_}, {DNNL_ARG_DST, c_}};
  if (desc.bias) {
    bias_ = memory(bias_md, cpu_engine(), DNNL_MEMORY_NONE);
    args_.emplace(DNNL_ARG_BIAS, bias_);
  }
  valid_ = true;
}

void Gemm::run(const void* a, const void* b, const float* bias, void* c) {
  ScopedThreads scope(threads_);
  a_.set_data_handle(const_cast<void*>(a));
  b_.set_data_handle(const_cast<void*>(b));
  c_.set_data_handle(c);
  if (desc_.bias) bias_.set_data_handle(const_cast<float*>(bias));
  primitive_.execute(cpu_stream(), args_);
  cpu_stream().wait();
}

std::string Gemm::kernel() const { return kernel_; }

void to_bf16(const float* src, uint16_t* dst, int64_t count) {
  int64_t i = 0;
#if defined(__AVX512BF16__) && defined(__AVX512F__)
  for (; i + 16 <= count; i += 16) {
    const __m256bh packed = _mm512_cvtneps_pbh(_mm512_loadu_ps(src + i));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(dst + i), reinterpret_cast<const __m256i&>(packed));
  }
#endif
  for (; i < count; ++i) {
    uint32_t bits;
    std::memcpy(&bits, src + i, sizeof(bits));
    if ((bits & 0x7f800000u) == 0x7f800000u && (bits & 0x007fffffu)) {
      dst[i] = static_cast<uint16_t>((bits >> 16) | 0x0040u);  // keep NaN a (quiet) NaN
    } else {
      bits += 0x7fffu + ((bits >> 16) & 1u);
      dst[i] = static_cast<uint16_t>(bits >> 16);
    }
  }
}

}  // namespace surf::nn::detail
