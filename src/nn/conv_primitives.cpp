#include "conv_primitives.h"

#include "surf/common/check.h"

namespace surf::nn::detail {

using dnnl::memory;
using tag = dnnl::memory::format_tag;

namespace {

memory::data_type data_type(DType type) {
  return type == DType::kBf16 ? memory::data_type::bf16 : memory::data_type::f32;
}

}  // namespace

ConvPrimitives::Port ConvPrimitives::make_port(const memory::desc& user_md, const memory::desc& native_md,
                                               bool input) {
  Port port;
  port.user = memory(user_md, cpu_engine(), DNNL_MEMORY_NONE);
  if (user_md == native_md) {
    port.native = port.user;
    return port;
  }
  port.reorders = true;
  port.native = memory(native_md, cpu_engine());  // owned by oneDNN, allocated once
  if (input) {
    port.to_native = dnnl::reorder(port.user, port.native);
  } else {
    port.to_user = dnnl::reorder(port.native, port.user);
  }
  return port;
}

void ConvPrimitives::load(Port& port, const void* data) {
  port.user.set_data_handle(const_cast<void*>(data));
  if (port.reorders) port.to_native.execute(cpu_stream(), port.user, port.native);
}

void ConvPrimitives::store(Port& port, void* data) {
  port.user.set_data_handle(data);
  if (port.reorders) port.to_user.execute(cpu_stream(), port.native, port.user);
}

ConvPrimitives::ConvPrimitives(const ConvShape& s, DType type, bool relu, ConvLayout layout,
                               bool need_backward_data, int max_threads, ConvBoundary src_io, ConvBoundary dst_io)
    : shape_(s), layout_(layout), has_backward_data_(need_backward_data) {
  try {
    build(type, relu, max_threads, src_io, dst_io);
  } catch (const dnnl::error& e) {
    // oneDNN 2.6 implements bf16 convolutions only for avx512_core and newer: say so instead of its generic
    // "could not create a primitive descriptor iterator".
    throw std::runtime_error(str("conv: oneDNN has no ", type == DType::kBf16 ? "bf16" : "fp32",
                                 " convolution for this shape on this CPU (", e.what(), ")",
                                 type == DType::kBf16 ? "; oneDNN 2.6 runs bf16 convolutions only on AVX-512 CPUs" : ""));
  }
}

bool bf16_convolution_supported() {
  static const bool supported = [] {
    ConvShape s;
    s.batch = 1, s.in_channels = 8, s.out_channels = 8, s.height = 5, s.width = 5, s.kernel = 3;
    try {
      ConvPrimitives probe(s, DType::kBf16, false, ConvLayout::kBlocked, true, 1);
      return true;
    } catch (const std::runtime_error&) {
      return false;
    }
  }();
  return supported;
}

int blocked_channel_block() {
  static const int block = [] {
    const memory::dims src{1, 32, 8, 8}, weights{32, 32, 3, 3}, dst{1, 32, 6, 6}, bias{32};
    const auto f32 = memory::data_type::f32;
    const dnnl::convolution_forward::desc desc(
        dnnl::prop_kind::forward_training, dnnl::algorithm::convolution_direct, memory::desc(src, f32, tag::any),
        memory::desc(weights, f32, tag::any), memory::desc(bias, f32, tag::x), memory::desc(dst, f32, tag::any),
        {1, 1}, {0, 0}, {0, 0});
    const dnnl::convolution_forward::primitive_desc pd(desc, cpu_engine());
    const dnnl_blocking_desc_t& blocking = pd.dst_desc().data.format_desc.blocking;
    return blocking.inner_nblks > 0 ? static_cast<int>(blocking.inner_blks[0]) : 1;
  }();
  return block;
}

void ConvPrimitives::build(DType type, bool relu, int max_threads, ConvBoundary src_io, ConvBoundary dst_io) {
  const ConvShape& s = shape_;
  const ConvLayout layout = layout_;
  const bool need_backward_data = has_backward_data_;
  require(s.batch > 0 && s.in_channels > 0 && s.out_channels > 0 && s.kernel > 0 && s.stride > 0,
          str("conv: non-positive shape (batch ", s.batch, ", channels ", s.in_channels, "->", s.out_channels,
              ", kernel ", s.kernel, ", stride ", s.stride, ")"));
  require(s.height >= s.kernel && s.width >= s.kernel,
          str("conv: input ", s.height, "x", s.width, " is smaller than the kernel ", s.kernel));
  threads_ = threads_for_flops(2.0 * s.macs(), max_threads);
  ScopedThreads scope(threads_);

  const memory::data_type dt = data_type(type), f32 = memory::data_type::f32;
  const memory::dims src_dims = {s.batch, s.in_channels, s.height, s.width};
  const memory::dims weight_dims = {s.out_channels, s.in_channels, s.kernel, s.kernel};
  const memory::dims bias_dims = {s.out_channels};
  const memory::dims dst_dims = {s.batch, s.out_channels, s.out_height(), s.out_width()};
  const memory::dims strides = {s.stride, s.stride}, padding = {0, 0};

  // The caller's layouts.
  memory::desc user_src(src_dims, dt, tag::nchw);
  const memory::desc user_weights(weight_dims, dt, tag::oihw);
  memory::desc user_dst(dst_dims, f32, tag::nchw);
  const memory::desc user_bias(bias_dims, f32, tag::x);
  memory::desc user_diff_dst(dst_dims, dt, tag::nchw), user_diff_src(src_dims, f32, tag::nchw);
  const memory::desc user_diff_weights(weight_dims, f32, tag::oihw);
  // What the primitives are asked for: NCHW, NHWC, or "any" so oneDNN picks its blocked layouts. Weights are
  // "any" except in the plain layout.
  const tag act = layout == ConvLayout::kBlocked ? tag::any : layout == ConvLayout::kChannelsLast ? tag::nhwc : tag::nchw;
  const tag wei = layout == ConvLayout::kPlain ? tag::oihw : tag::any;
  const bool bf16 = type == DType::kBf16;
  // A bf16 layer chained at its output (kNative, blocked) writes its activations as bf16: the next layer
  // would round them to bf16 anyway, so the values are the same and the fp32 copy and two reorders go.
  const bool bf16_native_dst = bf16 && dst_io == ConvBoundary::kNative && layout == ConvLayout::kBlocked;
  const memory::desc q_src(src_dims, dt, act), q_weights(weight_dims, dt, wei);
  const memory::desc q_diff_dst(dst_dims, dt, act);
  const memory::desc q_diff_weights(weight_dims, f32, wei);

  dnnl::post_ops ops;
  if (relu) ops.append_eltwise(1.0f, dnnl::algorithm::eltwise_relu, 0.0f, 0.0f);
  dnnl::primitive_attr attr;
  attr.set_post_ops(ops);
  auto forward_pd = [&](memory::data_type dst_type) {
    const dnnl::convolution_forward::desc desc(dnnl::prop_kind::forward_training,
                                               dnnl::algorithm::convolution_direct, q_src, q_weights, user_bias,
                                               memory::desc(dst_dims, dst_type, act), strides, padding, padding);
    return dnnl::convolution_forward::primitive_desc(desc, attr, cpu_engine());
  };
  dnnl::convolution_forward::primitive_desc fwd_pd = forward_pd(bf16_native_dst ? dt : f32);
  const auto unpadded = [](const memory::desc& native, const memory::dims& dims) {
    return native.get_size() == memory::desc(dims, native.data_type(), tag::nchw).get_size();
  };
  if (bf16_native_dst && !unpadded(fwd_pd.dst_desc(), dst_dims)) fwd_pd = forward_pd(f32);  // padded: NCHW fp32
  forward_ = dnnl::convolution_forward(fwd_pd);
  kernel_fwd_ = fwd_pd.impl_info_str();
  // Other boundaries: the caller's buffers take NHWC or the forward's own layouts (unpadded only: the ReLU mask
  // and the buffer sizes assume NCHW's element count). fp32 layers pass fp32 there; bf16 layers pass bf16 in
  // the native layouts (activations and their gradients), and NHWC is fp32 only.
  const bool fp32 = type == DType::kF32;
  const bool native_ok = layout != ConvLayout::kPlain;
  if (fp32 && src_io == ConvBoundary::kNhwc) {
    user_src = user_diff_src = memory::desc(src_dims, f32, tag::nhwc);
    src_native_ = true;
  } else if (src_io == ConvBoundary::kNative && native_ok && (fp32 || layout == ConvLayout::kBlocked) &&
             unpadded(fwd_pd.src_desc(), src_dims)) {
    user_src = user_diff_src = fwd_pd.src_desc();  // bf16: the input gradient is bf16 in that layout too
    src_native_ = true;
  }
  if (fp32 && dst_io == ConvBoundary::kNhwc) {
    user_dst = user_diff_dst = memory::desc(dst_dims, f32, tag::nhwc);
    dst_native_ = true;
  } else if (dst_io == ConvBoundary::kNative && native_ok && (fp32 || fwd_pd.dst_desc().data_type() == dt) &&
             unpadded(fwd_pd.dst_desc(), dst_dims)) {
    user_dst = user_diff_dst = fwd_pd.dst_desc();
    dst_native_ = true;
  }
  io_src_ = user_src;
  io_dst_ = user_dst;
  fwd_src_ = make_port(user_src, fwd_pd.src_desc(), true);
  fwd_weights_ = make_port(user_weights, fwd_pd.weights_desc(), true);
  fwd_bias_ = make_port(user_bias, fwd_pd.bias_desc(), true);
  fwd_dst_ = make_port(user_dst, fwd_pd.dst_desc(), false);

  if (need_backward_data) {
    // A bf16 layer with a native input writes its input gradient as bf16 in the forward's input layout.
    const memory::desc q_diff_src = bf16 && src_native_ ? fwd_pd.src_desc() : memory::desc(src_dims, f32, act);
    const dnnl::convolution_backward_data::desc bwd_d_desc(dnnl::algorithm::convolution_direct, q_diff_src,
                                                           q_weights, q_diff_dst, strides, padding, padding);
    const dnnl::convolution_backward_data::primitive_desc bwd_d_pd(bwd_d_desc, cpu_engine(), fwd_pd);
    backward_data_ = dnnl::convolution_backward_data(bwd_d_pd);
    kernel_bwd_d_ = bwd_d_pd.impl_info_str();
    bwd_d_diff_dst_ = make_port(user_diff_dst, bwd_d_pd.diff_dst_desc(), true);
    bwd_d_weights_ = make_port(user_weights, bwd_d_pd.weights_desc(), true);
    bwd_d_diff_src_ = make_port(user_diff_src, bwd_d_pd.diff_src_desc(), false);
  }

  const dnnl::convolution_backward_weights::desc bwd_w_desc(dnnl::algorithm::convolution_direct, q_src,
                                                            q_diff_weights, user_bias, q_diff_dst, strides,
                                                            padding, padding);
  const dnnl::convolution_backward_weights::primitive_desc bwd_w_pd(bwd_w_desc, cpu_engine(), fwd_pd);
  backward_weights_ = dnnl::convolution_backward_weights(bwd_w_pd);
  kernel_bwd_w_ = bwd_w_pd.impl_info_str();
  // The weight gradient reads the forward's input: reuse the forward's buffer when the layouts agree.
  backward_src_is_forward_src_ = bwd_w_pd.src_desc() == fwd_pd.src_desc();
  if (!backward_src_is_forward_src_) bwd_w_src_ = make_port(user_src, bwd_w_pd.src_desc(), true);
  bwd_w_diff_dst_ = make_port(user_diff_dst, bwd_w_pd.diff_dst_desc(), true);
  bwd_w_diff_weights_ = make_port(user_diff_weights, bwd_w_pd.diff_weights_desc(), false);
  bwd_w_diff_bias_ = make_port(user_bias, bwd_w_pd.diff_bias_desc(), false);
}

void ConvPrimitives::forward(const void* src, const void* weights, const float* bias, void* dst) {
  ScopedThreads scope(threads_);
  load(fwd_src_, src);
  load(fwd_weights_, weights);
  load(fwd_bias_, bias);
  fwd_dst_.user.set_data_handle(dst);
  forward_.execute(cpu_stream(), {{DNNL_ARG_SRC, fwd_src_.native},
                                  {DNNL_ARG_WEIGHTS, fwd_weights_.native},
                                  {DNNL_ARG_BIAS, fwd_bias_.native},
                                  {DNNL_ARG_DST, fwd_dst_.native}});
  store(fwd_dst_, dst);
  cpu_stream().wait();
  src_forwarded_ = true;
  last_weights_diff_dst_ = nullptr;
}

void ConvPrimitives::backward_data(const void* diff_dst, const void* weights, void* diff_src) {
  require(has_backward_data_, "conv: backward_data on a layer built without it");
  ScopedThreads scope(threads_);
  // Right after backward_weights on the same gradient, its reordered copy serves here too.
  const bool reuse = diff_dst == last_weights_diff_dst_ && bwd_d_diff_dst_.reorders && bwd_w_diff_dst_.reorders &&
                     bwd_d_diff_dst_.native.get_desc() == bwd_w_diff_dst_.native.get_desc();
  if (!reuse) load(bwd_d_diff_dst_, diff_dst);
  last_weights_diff_dst_ = nullptr;
  load(bwd_d_weights_, weights);
  bwd_d_diff_src_.user.set_data_handle(diff_src);
  backward_data_.execute(cpu_stream(), {{DNNL_ARG_DIFF_DST, reuse ? bwd_w_diff_dst_.native : bwd_d_diff_dst_.native},
                                        {DNNL_ARG_WEIGHTS, bwd_d_weights_.native},
                                        {DNNL_ARG_DIFF_SRC, bwd_d_diff_src_.native}});
  store(bwd_d_diff_src_, diff_src);
  cpu_stream().wait();
}

void ConvPrimitives::backward_weights(const void* diff_dst, float* diff_weights, float* diff_bias) {
  require(src_forwarded_, "conv: backward_weights before any forward");
  ScopedThreads scope(threads_);
  // The forward's src port still points at (or holds a reordered copy of) the last forward input.
  if (!backward_src_is_forward_src_) {
    load(bwd_w_src_, fwd_src_.user.get_data_handle());
  }
  const memory& src = backward_src_is_forward_src_ ? fwd_src_.native : bwd_w_src_.native;
  load(bwd_w_diff_dst_, diff_dst);
  last_weights_diff_dst_ = diff_dst;
  bwd_w_diff_weights_.user.set_data_handle(diff_weights);
  bwd_w_diff_bias_.user.set_data_handle(diff_bias);
  backward_weights_.execute(cpu_stream(), {{DNNL_ARG_SRC, src},
                                           {DNNL_ARG_DIFF_DST, bwd_w_diff_dst_.native},
                                           {DNNL_ARG_DIFF_WEIGHTS, bwd_w_diff_weights_.native},
                                           {DNNL_ARG_DIFF_BIAS, bwd_w_diff_bias_.native}});
  store(bwd_w_diff_weights_, diff_weights);
  store(bwd_w_diff_bias_, diff_bias);
  cpu_stream().wait();
}

std::string ConvPrimitives::kernels() const {
  return kernel_fwd_ + " / " + (has_backward_data_ ? kernel_bwd_d_ : std::string("-")) + " / " + kernel_bwd_w_;
}

}  // namespace surf::nn::detail
