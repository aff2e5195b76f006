#include "surf/nn/conv2d.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "conv_primitives.h"
#include "gemm.h"
#include "init.h"
#include "surf/common/check.h"
#include "surf/nn/serialize.h"

namespace surf::nn {

using detail::ConvPrimitives;
using detail::ConvShape;
using detail::DType;

int blocked_channel_block() { return detail::blocked_channel_block(); }

ConvLayout parse_conv_layout(const std::string& text) {
  if (text == "plain") return ConvLayout::kPlain;
  if (text == "blocked") return ConvLayout::kBlocked;
  if (text == "channels_last") return ConvLayout::kChannelsLast;
  throw std::invalid_argument(str("unknown conv layout '", text, "' (expected plain, blocked or channels_last)"));
}

std::string to_string(ConvLayout layout) {
  switch (layout) {
    case ConvLayout::kPlain:
      return "plain";
    case ConvLayout::kBlocked:
      return "blocked";
    case ConvLayout::kChannelsLast:
      return "channels_last";
  }
  return "?";
}

void Conv2dSpec::validate() const {
  require(in_channels > 0, str("Conv2dSpec: in_channels must be > 0, got ", in_channels));
  require(out_channels > 0, str("Conv2dSpec: out_channels must be > 0, got ", out_channels));
  require(kernel > 0, str("Conv2dSpec: kernel must be > 0, got ", kernel));
  require(stride > 0, str("Conv2dSpec: stride must be > 0, got ", stride));
  require(height >= kernel && width >= kernel,
          str("Conv2dSpec: input ", height, "x", width, " is smaller than the kernel ", kernel));
}

int64_t Conv2dSpec::num_parameters() const {
  return static_cast<int64_t>(out_channels) * in_channels * kernel * kernel + out_channels;
}

int64_t Conv2dSpec::macs_per_sample() const {
  return static_cast<int64_t>(out_channels) * out_height() * out_width() * in_channels * kernel * kernel;
}

std::string Conv2dSpec::describe() const {
  return str("conv ", in_channels, "x", height, "x", width, " -> ", out_channels, "x", out_height(), "x",
             out_width(), " k", kernel, " s", stride, relu ? " relu" : "");
}

bool Conv2dSpec::operator==(const Conv2dSpec& o) const {
  return in_channels == o.in_channels && out_channels == o.out_channels && height == o.height &&
         width == o.width && kernel == o.kernel && stride == o.stride && relu == o.relu;
}

namespace {
constexpr size_t kMaxCachedBatchSizes = 4;  // each holds batch-sized activations: keep the memory bounded
}

struct Conv2d::Impl {
  struct Workspace {
    int64_t batch = 0;
    std::unique_ptr<ConvPrimitives> primitives;
    const Matrix* input = nullptr;  // fp32: what the forward read (input_copy, or the caller's)
    Matrix input_copy;
    std::vector<uint16_t> input_bf16;
    Matrix output, dz, grad_input, grad_weight, grad_bias;
    std::vector<uint16_t> dz_bf16;
    std::vector<uint16_t> output_bf16, grad_input_bf16;  // bf16 chaining: native-layout activations
  };

  Conv2dSpec spec;
  Precision precision = Precision::kFp32;
  ConvLayout layout = ConvLayout::kBlocked;
  int thread_cap = 0;
  ConvBoundary input_boundary = ConvBoundary::kNchw, output_boundary = ConvBoundary::kNchw;
  Parameter weight, bias;
  std::vector<uint16_t> weight_bf16;
  uint64_t weight_bf16_version = 0;
  std::map<int64_t, std::unique_ptr<Workspace>> cache;
  Workspace* last = nullptr;
  Matrix empty;

  bool bf16() const { return precision == Precision::kBf16; }

  const void* weight_data() {
    if (!bf16()) return weight.value().data();
    if (weight_bf16_version != weight.version()) {
      weight_bf16.resize(weight.size());
      detail::to_bf16(weight.value().data(), weight_bf16.data(), weight.size());
      weight_bf16_version = weight.version();
    }
    return weight_bf16.data();
  }

  Workspace& workspace(int64_t batch) {
    auto found = cache.find(batch);
    if (found != cache.end()) return *found->second;
    if (cache.size() >= kMaxCachedBatchSizes) {
      cache.clear();
      last = nullptr;
    }
    auto work = std::make_unique<Workspace>();
    work->batch = batch;
    ConvShape shape;
    shape.batch = batch;
    shape.in_channels = spec.in_channels;
    shape.out_channels = spec.out_channels;
    shape.height = spec.height;
    shape.width = spec.width;
    shape.kernel = spec.kernel;
    shape.stride = spec.stride;
    // The backward-data primitive is built too: whether a caller wants the input gradient is per call.
    work->primitives = std::make_unique<ConvPrimitives>(shape, bf16() ? DType::kBf16 : DType::kF32, spec.relu,
                                                        layout, true, thread_cap, input_boundary, output_boundary);
    if (bf16() && work->primitives->dst_native()) {
      work->output_bf16.resize(static_cast<size_t>(batch * spec.output_size()));
    } else {
      work->output.resize(batch, spec.output_size());
    }
    return *cache.emplace(batch, std::move(work)).first->second;
  }

  // Parameter gradients from diff_dst (bf16 or fp32 per the precision), accumulated.
  void accumulate_weight_grads(Workspace& work, const void* diff_dst) {
    // oneDNN overwrites its weight gradient: compute into scratch, then accumulate.
    work.grad_weight.resize(weight.value().rows(), weight.value().cols());
    work.grad_bias.resize(1, spec.out_channels);
    work.primitives->backward_weights(diff_dst, work.grad_weight.data(), work.grad_bias.data());
    weight.mutable_grad() += work.grad_weight;
    bias.mutable_grad() += work.grad_bias;
  }
};

Conv2d::Conv2d(const Conv2dSpec& spec, Rng& rng, double gain, Precision precision, ConvLayout layout)
    : impl_(std::make_unique<Impl>()) {
  spec.validate();
  require(gain > 0 && std::isfinite(gain), str("Conv2d: gain must be positive, got ", gain));
  Impl& im = *impl_;
  im.spec = spec;
  im.precision = resolve(precision);
  im.layout = layout;
  const int fan_in = spec.in_channels * spec.kernel * spec.kernel;
  im.weight = Parameter("conv.weight", spec.out_channels, fan_in);
  im.bias = Parameter("conv.bias", 1, spec.out_channels);
  Matrix& w = im.weight.mutable_value();
  detail::init_orthogonal(w, rng);
  w *= static_cast<float>(gain);
}

Conv2d::~Conv2d() = default;
Conv2d::Conv2d(Conv2d&&) noexcept = default;
Conv2d& Conv2d::operator=(Conv2d&&) noexcept = default;

const Conv2dSpec& Conv2d::spec() const { return impl_->spec; }
Precision Conv2d::precision() const { return impl_->precision; }
ConvLayout Conv2d::layout() const { return impl_->layout; }

void Conv2d::set_max_threads(int threads) {
  require(threads >= 0, str("Conv2d set_max_threads: must be >= 0, got ", threads));
  impl_->thread_cap = threads;
  release_workspaces();
}

const Matrix& Conv2d::forward(const Matrix& input) { return run_forward(input, true); }

const Matrix& Conv2d::forward_no_copy(const Matrix& input) { return run_forward(input, false); }

const Matrix& Conv2d::run_forward(const Matrix& input, bool copy) {
  Impl& im = *impl_;
  require(input.rows() > 0, "Conv2d forward: empty batch");
  require(input.cols() == im.spec.input_size(),
          str("Conv2d forward: input has ", input.cols(), " columns, ", im.spec.describe(), " expects ",
              im.spec.input_size(), " (", im.spec.in_channels, "x", im.spec.height, "x", im.spec.width, ")"));
  Impl::Workspace& work = im.workspace(input.rows());
  require(!im.bf16() || (!work.primitives->src_native() && !work.primitives->dst_native()),
          "Conv2d forward: a bf16 layer with native boundaries runs through forward_bf16_chained");
  const void* src = input.data();
  if (im.bf16()) {
    work.input_bf16.resize(input.size());
    detail::to_bf16(input.data(), work.input_bf16.data(), input.size());
    src = work.input_bf16.data();
    work.input = nullptr;
  } else if (copy) {
    work.input_copy = input;
    work.input = &work.input_copy;
    src = work.input_copy.data();
  } else {
    work.input = &input;
  }
  work.primitives->forward(src, im.weight_data(), im.bias.value().data(), work.output.data());
  im.last = &work;
  return work.output;
}

const Matrix& Conv2d::backward(const Matrix& grad_output, bool want_input_grad) {
  Impl& im = *impl_;
  require(im.last != nullptr, "Conv2d backward: no forward pass to differentiate (call forward first)");
  Impl::Workspace& work = *im.last;
  require(grad_output.rows() == work.batch && grad_output.cols() == im.spec.output_size(),
          str("Conv2d backward: grad_output is ", grad_output.rows(), "x", grad_output.cols(), ", expected ",
              work.batch, "x", im.spec.output_size()));
  if (!im.bf16()) {
    require(work.input != nullptr && work.input->rows() == work.batch,
            "Conv2d backward: the forward input is gone (it must outlive backward)");
  }
  const float* dz = grad_output.data();
  if (im.spec.relu) {
    // ReLU'(z) from its output: the gradient passes where the output is positive.
    work.dz.resize(grad_output.rows(), grad_output.cols());
    const float* __restrict y = work.output.data();
    const float* __restrict g = grad_output.data();
    float* __restrict d = work.dz.data();
    const int64_t n = grad_output.size();
    for (int64_t i = 0; i < n; ++i) d[i] = y[i] > 0.0f ? g[i] : 0.0f;
    dz = work.dz.data();
  }
  const void* diff_dst = dz;
  if (im.bf16()) {
    work.dz_bf16.resize(grad_output.size());
    detail::to_bf16(dz, work.dz_bf16.data(), grad_output.size());
    diff_dst = work.dz_bf16.data();
  }
  im.accumulate_weight_grads(work, diff_dst);
  if (!want_input_grad) return im.empty;
  work.grad_input.resize(work.batch, im.spec.input_size());
  work.primitives->backward_data(diff_dst, im.weight_data(), work.grad_input.data());
  return work.grad_input;
}

void Conv2d::prepare(int64_t batch) {
  require(batch > 0, str("Conv2d prepare: batch must be > 0, got ", batch));
  impl_->last = &impl_->workspace(batch);
}

const void* Conv2d::forward_bf16_chained(const uint16_t* input, int64_t batch) {
  Impl& im = *impl_;
  require(im.bf16(), "Conv2d forward_bf16_chained: the layer is not bf16");
  require(input != nullptr && batch > 0, "Conv2d forward_bf16_chained: no input");
  Impl::Workspace& work = im.workspace(batch);
  void* dst = work.primitives->dst_native() ? static_cast<void*>(work.output_bf16.data())
                                            : static_cast<void*>(work.output.data());
  work.input = nullptr;
  work.primitives->forward(input, im.weight_data(), im.bias.value().data(), dst);
  im.last = &work;
  return dst;
}

const uint16_t* Conv2d::backward_bf16_chained(const void* grad_output, bool want_input_grad) {
  Impl& im = *impl_;
  require(im.bf16(), "Conv2d backward_bf16_chained: the layer is not bf16");
  require(im.last != nullptr, "Conv2d backward_bf16_chained: no forward pass to differentiate");
  require(grad_output != nullptr, "Conv2d backward_bf16_chained: no gradient");
  Impl::Workspace& work = *im.last;
  const int64_t n = work.batch * im.spec.output_size();
  work.dz_bf16.resize(static_cast<size_t>(n));
  uint16_t* __restrict d = work.dz_bf16.data();
  if (work.primitives->dst_native()) {
    // bf16 in and out; the ReLU passes the gradient where the (bf16) output is positive, as the fp32 test
    // y > 0 would: rounding keeps the sign, and only denormals (flushed by the conversion) could differ.
    const uint16_t* __restrict g = static_cast<const uint16_t*>(grad_output);
    const uint16_t* __restrict y = work.output_bf16.data();
    if (im.spec.relu) {
      for (int64_t i = 0; i < n; ++i) d[i] = (y[i] & 0x8000u) == 0 && y[i] != 0 ? g[i] : uint16_t{0};
    } else {
      std::copy(g, g + n, d);
    }
  } else {
    const float* g = static_cast<const float*>(grad_output);
    if (im.spec.relu) {
      work.dz.resize(work.batch, im.spec.output_size());
      const float* __restrict y = work.output.data();
      float* __restrict z = work.dz.data();
      for (int64_t i = 0; i < n; ++i) z[i] = y[i] > 0.0f ? g[i] : 0.0f;
      g = work.dz.data();
    }
    detail::to_bf16(g, d, n);
  }
  im.accumulate_weight_grads(work, d);
  if (!want_input_grad) return nullptr;
  require(work.primitives->src_native(),
          "Conv2d backward_bf16_chained: an input gradient needs a native (chained) input boundary");
  work.grad_input_bf16.resize(static_cast<size_t>(work.batch * im.spec.input_size()));
  work.primitives->backward_data(d, im.weight_data(), work.grad_input_bf16.data());
  return work.grad_input_bf16.data();
}

const Matrix& Conv2d::output() const { return impl_->last ? impl_->last->output : impl_->empty; }

void Conv2d::zero_grad() {
  impl_->weight.zero_grad();
  impl_->bias.zero_grad();
}

void Conv2d::release_workspaces() {
  impl_->cache.clear();
  impl_->last = nullptr;
}

std::vector<Parameter*> Conv2d::parameters() { return {&impl_->weight, &impl_->bias}; }
std::vector<const Parameter*> Conv2d::parameters() const { return {&impl_->weight, &impl_->bias}; }

void Conv2d::copy_from(const Conv2d& other) {
  require(other.spec() == spec(),
          str("Conv2d copy_from: spec mismatch (", other.spec().describe(), " vs ", spec().describe(), ")"));
  impl_->weight.mutable_value() = other.impl_->weight.value();
  impl_->bias.mutable_value() = other.impl_->bias.value();
}

void Conv2d::set_boundaries(ConvBoundary input, ConvBoundary output) {
  impl_->input_boundary = input;
  impl_->output_boundary = output;
  release_workspaces();
}

bool Conv2d::chains_after(const Conv2d& previous) const {
  const Impl::Workspace* mine = impl_->last;
  const Impl::Workspace* theirs = previous.impl_->last;
  if (!mine || !theirs || mine->batch != theirs->batch) return false;
  return mine->primitives->io_src_desc() == theirs->primitives->io_dst_desc();
}

bool Conv2d::non_nchw_input() const { return impl_->last && impl_->last->primitives->src_native(); }
bool Conv2d::non_nchw_output() const { return impl_->last && impl_->last->primitives->dst_native(); }

std::string Conv2d::kernels() const {
  if (impl_->cache.empty()) return "";
  return impl_->cache.begin()->second->primitives->kernels();
}

void Conv2d::write(BinaryWriter& out) const {
  const Conv2dSpec& s = spec();
  out.text("net", "conv2d");
  out.u32("in_channels", static_cast<uint32_t>(s.in_channels));
  out.u32("out_channels", static_cast<uint32_t>(s.out_channels));
  out.u32("height", static_cast<uint32_t>(s.height));
  out.u32("width", static_cast<uint32_t>(s.width));
  out.u32("kernel", static_cast<uint32_t>(s.kernel));
  out.u32("stride", static_cast<uint32_t>(s.stride));
  out.u32("relu", s.relu ? 1u : 0u);
  out.matrix("weight", impl_->weight.value());
  out.matrix("bias", impl_->bias.value());
}

void Conv2d::read(BinaryReader& in) {
  if (in.text("net") != "conv2d") throw std::runtime_error("checkpoint: expected a conv2d layer");
  Conv2dSpec stored;
  stored.in_channels = static_cast<int>(in.u32("in_channels"));
  stored.out_channels = static_cast<int>(in.u32("out_channels"));
  stored.height = static_cast<int>(in.u32("height"));
  stored.width = static_cast<int>(in.u32("width"));
  stored.kernel = static_cast<int>(in.u32("kernel"));
  stored.stride = static_cast<int>(in.u32("stride"));
  stored.relu = in.u32("relu") != 0;
  if (stored != spec()) {
    throw std::runtime_error(str("checkpoint: conv2d architecture mismatch: file has ", stored.describe(),
                                 ", this layer is ", spec().describe()));
  }
  Matrix w, b;
  in.matrix("weight", w, impl_->weight.value().rows(), impl_->weight.value().cols());
  in.matrix("bias", b, 1, spec().out_channels);
  if (!w.allFinite() || !b.allFinite()) throw std::runtime_error("checkpoint: conv2d weights hold NaN/inf");
  impl_->weight.mutable_value() = std::move(w);
  impl_->bias.mutable_value() = std::move(b);
}

}  // namespace surf::nn
