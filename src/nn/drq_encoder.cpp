#include "surf/nn/drq_encoder.h"

#include <algorithm>
#include <cmath>

#include "surf/common/check.h"
#include "gemm.h"
#include "surf/nn/serialize.h"

namespace surf::nn {

void DrqEncoderSpec::validate() const {
  require(channels > 0, str("DrqEncoderSpec: channels must be > 0, got ", channels));
  require(filters > 0, str("DrqEncoderSpec: filters must be > 0, got ", filters));
  require(layers > 0, str("DrqEncoderSpec: layers must be > 0, got ", layers));
  require(kernel > 0 && first_stride > 0,
          str("DrqEncoderSpec: kernel and first_stride must be > 0, got ", kernel, ", ", first_stride));
  int h = height, w = width;
  for (int i = 0; i < layers; ++i) {
    require(h >= kernel && w >= kernel, str("DrqEncoderSpec: image ", height, "x", width, " shrinks below the ",
                                            kernel, "x", kernel, " kernel at conv layer ", i));
    const int stride = i == 0 ? first_stride : 1;
    h = (h - kernel) / stride + 1;
    w = (w - kernel) / stride + 1;
  }
}

Conv2dSpec DrqEncoderSpec::conv(int layer) const {
  require(layer >= 0 && layer < layers, str("DrqEncoderSpec: no conv layer ", layer, " (of ", layers, ")"));
  Conv2dSpec s;
  s.in_channels = channels;
  s.height = height;
  s.width = width;
  s.kernel = kernel;
  s.stride = first_stride;
  s.out_channels = filters;
  s.relu = true;
  for (int i = 1; i <= layer; ++i) {
    s.height = s.out_height();
    s.width = s.out_width();
    s.in_channels = filters;
    s.stride = 1;
  }
  return s;
}

int64_t DrqEncoderSpec::output_dim() const { return conv(layers - 1).output_size(); }

int64_t DrqEncoderSpec::num_parameters() const {
  int64_t n = 0;
  for (int i = 0; i < layers; ++i) n += conv(i).num_parameters();
  return n;
}

int64_t DrqEncoderSpec::macs_per_sample() const {
  int64_t n = 0;
  for (int i = 0; i < layers; ++i) n += conv(i).macs_per_sample();
  return n;
}

std::string DrqEncoderSpec::describe() const {
  const Conv2dSpec last = conv(layers - 1);
  return str("drqv2 ", channels, "x", height, "x", width, " -> ", filters, "x", last.out_height(), "x",
             last.out_width(), " (", layers, " convs)");
}

bool DrqEncoderSpec::operator==(const DrqEncoderSpec& o) const {
  return channels == o.channels && height == o.height && width == o.width && filters == o.filters &&
         layers == o.layers && kernel == o.kernel && first_stride == o.first_stride;
}

struct DrqEncoder::Impl {
  DrqEncoderSpec spec;
  std::vector<Conv2d> convs;
  Matrix scaled;  // the first conv's input (it keeps a reference to it until backward)
  int64_t batch = 0;
  // Blocked: the convs hand activations and gradients to each other in oneDNN's blocked layout (no reorders in
  // between; measured ~20 % of the fp32 encoder's time, ~45 % of the bf16 one's, where the activations also
  // pass as bf16). Turned off if two layers ever disagree.
  bool chained = false;
  bool bf16 = false;
  std::vector<uint16_t> scaled_bf16;  // bf16 chaining: the first conv's input
  // The first conv (9 input channels, which blocked layouts pad to 16) computes on NHWC: the scaling pass
  // writes its input as NHWC, and the second conv reorders NHWC to its blocks.
  bool first_channels_last = false;
  bool nhwc_input = false;

  void set_chained(bool on) {
    chained = on;
    nhwc_input = on && first_channels_last;
    const size_t n = convs.size();
    for (size_t i = 0; i < n; ++i) {
      ConvBoundary in = on && i > 0 ? ConvBoundary::kNative : ConvBoundary::kNchw;
      ConvBoundary out = on && i + 1 < n ? ConvBoundary::kNative : ConvBoundary::kNchw;
      if (nhwc_input && i == 0) in = ConvBoundary::kNhwc;
      if (nhwc_input && i == 0 && n > 1) out = ConvBoundary::kNhwc;
      if (nhwc_input && i == 1) in = ConvBoundary::kNhwc;
      convs[i].set_boundaries(in, out);
    }
  }
  bool native_links() const {
    for (size_t i = 0; i + 1 < convs.size(); ++i)
      if (!convs[i].non_nchw_output()) return false;
    return convs.size() > 1;
  }
  const Matrix& run(int64_t rows) {
    const Matrix* h = &scaled;
    for (Conv2d& c : convs) h = &c.forward_no_copy(*h);  // every input is a buffer this encoder owns
    batch = rows;
    return *h;
  }
};

DrqEncoder::DrqEncoder(const DrqEncoderSpec& spec, Rng& rng, Precision precision, ConvLayout layout,
                       bool first_conv_channels_last)
    : impl_(std::make_unique<Impl>()) {
  spec.validate();
  impl_->spec = spec;
  const bool chain = layout == ConvLayout::kBlocked;
  impl_->bf16 = resolve(precision) == Precision::kBf16;
  impl_->first_channels_last = chain && !impl_->bf16 && first_conv_channels_last;  // an fp32 variant
  for (int i = 0; i < spec.layers; ++i) {
    const ConvLayout l = i == 0 && impl_->first_channels_last ? ConvLayout::kChannelsLast : layout;
    impl_->convs.emplace_back(spec.conv(i), rng, std::sqrt(2.0), precision, l);
  }
  if (chain) impl_->set_chained(true);
}

DrqEncoder::~DrqEncoder() = default;
DrqEncoder::DrqEncoder(DrqEncoder&&) noexcept = default;
DrqEncoder& DrqEncoder::operator=(DrqEncoder&&) noexcept = default;

const DrqEncoderSpec& DrqEncoder::spec() const { return impl_->spec; }
Precision DrqEncoder::precision() const { return impl_->convs.front().precision(); }

void DrqEncoder::set_max_threads(int threads) {
  for (Conv2d& c : impl_->convs) c.set_max_threads(threads);
}

const Matrix& DrqEncoder::forward(const uint8_t* frames, int64_t batch) {
  Impl& im = *impl_;
  require(frames != nullptr, "DrqEncoder forward: null frames");
  require(batch > 0, str("DrqEncoder forward: batch must be > 0, got ", batch));
  const int64_t size = im.spec.input_size();
  if (im.chained && im.bf16) return forward_bf16_chained(frames, batch);
  im.scaled.resize(batch, size);
  float* x = im.scaled.data();
  if (im.nhwc_input) {
    // Scale and transpose each stack from C x H x W to H x W x C in one pass.
    const int c_count = im.spec.channels;
    const int64_t plane = static_cast<int64_t>(im.spec.height) * im.spec.width;
    for (int64_t b = 0; b < batch; ++b) {
      const uint8_t* src = frames + b * size;
      float* dst = x + b * size;
      for (int c = 0; c < c_count; ++c)
        for (int64_t p = 0; p < plane; ++p) dst[p * c_count + c] = static_cast<float>(src[c * plane + p]) * (1.0f / 255.0f) - 0.5f;
    }
  } else {
    const int64_t n = batch * size;
    for (int64_t i = 0; i < n; ++i) x[i] = static_cast<float>(frames[i]) * (1.0f / 255.0f) - 0.5f;
  }
  const Matrix& out = im.run(batch);
  if (im.chained) {
    for (size_t i = 1; i < im.convs.size(); ++i) {
      if (!im.convs[i].chains_after(im.convs[i - 1])) {
        im.set_chained(false);  // correct but slower: NCHW between the layers
        return forward(frames, batch);
      }
    }
  }
  return out;
}

const Matrix& DrqEncoder::forward_bf16_chained(const uint8_t* frames, int64_t batch) {
  Impl& im = *impl_;
  for (size_t i = 0; i < im.convs.size(); ++i) {
    im.convs[i].prepare(batch);
    if (i > 0 && !im.convs[i].chains_after(im.convs[i - 1])) {
      im.set_chained(false);  // correct but slower: fp32 NCHW between the layers
      return forward(frames, batch);
    }
  }
  // The same values as the Matrix path: x/255 - 0.5 in fp32, then rounded to bf16 (in chunks).
  const int64_t n = batch * im.spec.input_size();
  im.scaled_bf16.resize(static_cast<size_t>(n));
  float chunk[4096];
  for (int64_t start = 0; start < n; start += 4096) {
    const int64_t m = std::min<int64_t>(4096, n - start);
    for (int64_t i = 0; i < m; ++i) chunk[i] = static_cast<float>(frames[start + i]) * (1.0f / 255.0f) - 0.5f;
    detail::to_bf16(chunk, im.scaled_bf16.data() + start, m);
  }
  const void* h = im.scaled_bf16.data();
  for (Conv2d& c : im.convs) h = c.forward_bf16_chained(static_cast<const uint16_t*>(h), batch);
  im.batch = batch;
  return im.convs.back().output();
}

const Matrix& DrqEncoder::forward(const std::vector<uint8_t>& frames, int64_t batch) {
  require(batch > 0 && static_cast<int64_t>(frames.size()) == batch * impl_->spec.input_size(),
          str("DrqEncoder forward: ", frames.size(), " bytes for batch ", batch, ", expected ",
              batch * impl_->spec.input_size(), " (", impl_->spec.describe(), ")"));
  return forward(frames.data(), batch);
}

void DrqEncoder::backward(const Matrix& grad_features) {
  Impl& im = *impl_;
  require(im.batch > 0, "DrqEncoder backward: no forward pass to differentiate");
  require(grad_features.rows() == im.batch && grad_features.cols() == im.spec.output_dim(),
          str("DrqEncoder backward: gradient is ", grad_features.rows(), "x", grad_features.cols(), ", expected ",
              im.batch, "x", im.spec.output_dim()));
  if (im.chained && im.bf16) {
    const void* g = grad_features.data();
    for (int i = static_cast<int>(im.convs.size()) - 1; i >= 0; --i) g = im.convs[i].backward_bf16_chained(g, i > 0);
    return;
  }
  const Matrix* g = &grad_features;
  for (int i = static_cast<int>(im.convs.size()) - 1; i >= 0; --i) g = &im.convs[i].backward(*g, i > 0);
}

void DrqEncoder::zero_grad() {
  for (Conv2d& c : impl_->convs) c.zero_grad();
}

void DrqEncoder::release_workspaces() {
  for (Conv2d& c : impl_->convs) c.release_workspaces();
  impl_->scaled = Matrix();
  impl_->scaled_bf16 = std::vector<uint16_t>();
  impl_->batch = 0;
}

std::vector<Parameter*> DrqEncoder::parameters() {
  std::vector<Parameter*> out;
  for (Conv2d& c : impl_->convs)
    for (Parameter* p : c.parameters()) out.push_back(p);
  return out;
}

std::vector<const Parameter*> DrqEncoder::parameters() const {
  std::vector<const Parameter*> out;
  for (const Conv2d& c : impl_->convs)
    for (const Parameter* p : c.parameters()) out.push_back(p);
  return out;
}

void DrqEncoder::copy_from(const DrqEncoder& other) {
  require(other.spec() == spec(), str("DrqEncoder copy_from: spec mismatch (", other.spec().describe(), " vs ",
                                      spec().describe(), ")"));
  for (size_t i = 0; i < impl_->convs.size(); ++i) impl_->convs[i].copy_from(other.impl_->convs[i]);
}

bool DrqEncoder::chains_natively() const { return impl_->chained && impl_->batch > 0 && impl_->native_links(); }

std::string DrqEncoder::kernels() const {
  std::string out;
  for (size_t i = 0; i < impl_->convs.size(); ++i)
    out += str("conv", i, ": ", impl_->convs[i].kernels(), "\n");
  return out;
}

void DrqEncoder::write(BinaryWriter& out) const {
  const DrqEncoderSpec& s = spec();
  out.text("net", "drqv2_encoder");
  out.u32("channels", static_cast<uint32_t>(s.channels));
  out.u32("height", static_cast<uint32_t>(s.height));
  out.u32("width", static_cast<uint32_t>(s.width));
  out.u32("filters", static_cast<uint32_t>(s.filters));
  out.u32("layers", static_cast<uint32_t>(s.layers));
  out.u32("kernel", static_cast<uint32_t>(s.kernel));
  out.u32("first_stride", static_cast<uint32_t>(s.first_stride));
  for (const Conv2d& c : impl_->convs) c.write(out);
}

void DrqEncoder::read(BinaryReader& in) {
  if (in.text("net") != "drqv2_encoder") throw std::runtime_error("checkpoint: expected a drqv2_encoder");
  DrqEncoderSpec stored;
  stored.channels = static_cast<int>(in.u32("channels"));
  stored.height = static_cast<int>(in.u32("height"));
  stored.width = static_cast<int>(in.u32("width"));
  stored.filters = static_cast<int>(in.u32("filters"));
  stored.layers = static_cast<int>(in.u32("layers"));
  stored.kernel = static_cast<int>(in.u32("kernel"));
  stored.first_stride = static_cast<int>(in.u32("first_stride"));
  if (stored != spec()) {
    throw std::runtime_error(str("checkpoint: encoder architecture mismatch: file has ", stored.describe(),
                                 ", this encoder is ", spec().describe()));
  }
  // Read into copies first so a failure part-way leaves this encoder unchanged.
  std::vector<Matrix> values;
  for (const Conv2d& c : impl_->convs) {
    Rng rng(0);
    Conv2d probe(c.spec(), rng, 1.0, Precision::kFp32, ConvLayout::kPlain);
    probe.read(in);
    for (const Parameter* p : probe.parameters()) values.push_back(p->value());
  }
  auto mine = parameters();
  for (size_t i = 0; i < mine.size(); ++i) mine[i]->mutable_value() = std::move(values[i]);
}

}  // namespace surf::nn
