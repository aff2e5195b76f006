// Internal: the three oneDNN convolution primitives of one layer at one batch size (forward with fused bias
// and optional ReLU, backward-data, backward-weights with the bias gradient), created once and reused.
// Callers always pass plain NCHW activations and OIHW weights; in the blocked layout the primitives run on
// the layouts oneDNN prefers (format_tag::any) and this class reorders at the boundaries.
#pragma once

#include <cstdint>
#include <string>
#include <unordered_map>

#include <oneapi/dnnl/dnnl.hpp>

#include "gemm.h"
#include "surf/nn/conv2d.h"

namespace surf::nn::detail {

struct ConvShape {
  int64_t batch = 0, in_channels = 0, out_channels = 0, height = 0, width = 0, kernel = 0, stride = 1;
  int64_t out_height() const { return (height - kernel) / stride + 1; }
  int64_t out_width() const { return (width - kernel) / stride + 1; }
  // Multiply-adds of one forward pass over the whole batch.
  double macs() const {
    return static_cast<double>(batch) * out_channels * out_height() * out_width() * in_channels * kernel * kernel;
  }
};

// Whether oneDNN can build bf16 convolutions on this CPU (2.6: AVX-512 only), probed once.
bool bf16_convolution_supported();
// The channel block of the layouts oneDNN picks for blocked fp32 convolutions on this CPU (8 on AVX2, 16 on
// AVX-512; 1 if it picks an unblocked one), probed once. Channel counts that are a multiple of it chain unpadded.
int blocked_channel_block();

class ConvPrimitives {
 public:
  // `type` is the element type of src, weights and diff_dst (bf16: fp32 accumulation, outputs and
  // gradients stay fp32). `need_backward_data` false skips that primitive (a first layer on data).
  // src_io / dst_io: the layout of the caller's src and diff_src (dst and diff_dst) buffers, so consecutive
  // layers chain without reorders. kNative only where the primitives' layout has no padding (same element
  // count as NCHW), else NCHW; see src_native() / dst_native(). kNhwc: fp32 only. A bf16 layer's native
  // buffers are bf16 (dst, diff_dst, src, diff_src; blocked layout only), its NCHW ones as below.
  ConvPrimitives(const ConvShape& shape, DType type, bool relu, ConvLayout layout, bool need_backward_data,
                 int max_threads, ConvBoundary src_io = ConvBoundary::kNchw,
                 ConvBoundary dst_io = ConvBoundary::kNchw);
  ConvPrimitives(const ConvPrimitives&) = delete;
  ConvPrimitives& operator=(const ConvPrimitives&) = delete;

  // dst = act(conv(src, weights) + bias); src [N,C,H,W], weights [O,C,k,k], dst [N,O,OH,OW] fp32 (bf16 at a
  // bf16 layer's native output).
  void forward(const void* src, const void* weights, const float* bias, void* dst);
  // diff_src = conv_transpose(diff_dst, weights), fp32 out (bf16 at a bf16 layer's native input). diff_dst is
  // what the ReLU mask already applied. Called right after backward_weights() with the same, unchanged
  // diff_dst, it reuses that reorder.
  void backward_data(const void* diff_dst, const void* weights, void* diff_src);
  // diff_weights [O,C,k,k], diff_bias [O] (both fp32, overwritten). Uses the src of the last forward().
  void backward_weights(const void* diff_dst, float* diff_weights, float* diff_bias);

  const ConvShape& shape() const { return shape_; }
  bool src_native() const { return src_native_; }
  bool dst_native() const { return dst_native_; }
  // The layouts of the caller's buffers (src_native / dst_native: not NCHW).
  const dnnl::memory::desc& io_src_desc() const { return io_src_; }
  const dnnl::memory::desc& io_dst_desc() const { return io_dst_; }
  int threads() const { return threads_; }
  // oneDNN implementation names, "fwd / bwd_d / bwd_w", e.g. "jit:avx2 / jit:avx2 / jit:avx2".
  std::string kernels() const;

 private:
  // One argument of one primitive: the caller's plain buffer, and the primitive's own buffer when its
  // layout differs (then a reorder runs between them).
  struct Port {
    dnnl::memory user, native;
    bool reorders = false;
    dnnl::reorder to_native, to_user;
  };
  void build(DType type, bool relu, int max_threads, ConvBoundary src_io, ConvBoundary dst_io);
  Port make_port(const dnnl::memory::desc& user_md, const dnnl::memory::desc& native_md, bool input);
  void load(Port& port, const void* data);  // input: caller -> native
  void store(Port& port, void* data);       // output: native -> caller

  ConvShape shape_;
  ConvLayout layout_;
  int threads_ = 1;
  bool has_backward_data_ = false;
  bool backward_src_is_forward_src_ = false;  // bwd_w reads the forward's native src buffer directly
  bool src_forwarded_ = false;
  const void* last_weights_diff_dst_ = nullptr;  // the gradient backward_weights just reordered
  bool src_native_ = false, dst_native_ = false;
  dnnl::memory::desc io_src_, io_dst_;
  dnnl::convolution_forward forward_;
  dnnl::convolution_backward_data backward_data_;
  dnnl::convolution_backward_weights backward_weights_;
  Port fwd_src_, fwd_weights_, fwd_bias_, fwd_dst_;
  Port bwd_d_diff_dst_, bwd_d_weights_, bwd_d_diff_src_;
  Port bwd_w_src_, bwd_w_diff_dst_, bwd_w_diff_weights_, bwd_w_diff_bias_;
  std::string kernel_fwd_, kernel_bwd_d_, kernel_bwd_w_;
};

}  // namespace surf::nn::detail
