#include "surf/nn/mlp.h"

#include <cmath>
#include <algorithm>
#include <cstring>
#include <map>

#include "activation_backward.h"
#include "gemm.h"
#include "init.h"
#include "surf/common/check.h"

namespace surf::nn {

using detail::DType;
using detail::Gemm;
using detail::GemmDesc;

namespace {

constexpr size_t kMaxCachedBatchSizes = 8;  // beyond this the shape caches are rebuilt (bounded memory)

using Bf16Buffer = std::vector<uint16_t>;

// Layers this narrow get their input gradient dz * W from a plain loop: a oneDNN product with an inner
// dimension of 1..16 is memory-bound and was measured 3-10x slower than this.
constexpr int kNarrowLayer = 16;

}  // namespace

struct Mlp::Impl {
  struct Layer {
    int in = 0, out = 0;
    Activation activation = Activation::kIdentity;
    Parameter weight, bias;
    Bf16Buffer weight_bf16;
    uint64_t weight_bf16_version = 0;
  };
  // Per batch size: the primitives and buffers of one pass (training or inference).
  struct LayerWork {
    Gemm forward, grad_weight_gemm, grad_input_gemm;
    // Post-activation output [batch, out], fp32: every layer in fp32 mode, only the last one in bf16 mode
    // (there a hidden layer writes bf16 straight into the next layer's input_bf16).
    Matrix output;
    Bf16Buffer input_bf16;  // bf16 copy of this layer's input (bf16 mode)
    Matrix dz;              // dL/d(pre-activation) [batch, out]
    Bf16Buffer dz_bf16;
    Matrix grad_input;  // dL/d(input of this layer) [batch, in]
    // backward_params_skipping_zero_rows: the weight- and input-gradient products of fewer rows, by row
    // count.
    std::map<int64_t, std::pair<Gemm, Gemm>> subset_gemms;
  };
  struct Workspace {
    int64_t batch = 0;
    Matrix input;  // fp32 mode: copy of the training input (what the first layer's weight gradient needs)
    std::vector<LayerWork> layers;
  };

  MlpSpec spec;
  Precision precision = Precision::kFp32;
  int thread_cap = 0;  // 0 = global setting
  std::vector<Layer> layers;
  std::map<int64_t, std::unique_ptr<Workspace>> train_cache, predict_cache;
  Matrix subset_grad;  // backward_params_skipping_zero_rows: the kept rows of grad_output
  Workspace* last_forward = nullptr;
  Matrix empty;

  DType dtype() const { return precision == Precision::kBf16 ? DType::kBf16 : DType::kF32; }
  bool bf16() const { return precision == Precision::kBf16; }

  void build(const MlpSpec& s, Precision p) {
    s.validate();
    spec = s;
    precision = resolve(p);
    layers.clear();
    int in = spec.input_dim;
    for (int i = 0; i < spec.num_layers(); ++i) {
      Layer layer;
      layer.in = in;
      layer.out = i < static_cast<int>(spec.hidden.size()) ? spec.hidden[i] : spec.output_dim;
      layer.activation = i + 1 < spec.num_layers() ? spec.hidden_activation : spec.output_activation;
      layer.weight = Parameter(str("layer", i, ".weight"), layer.out, layer.in);
      layer.bias = Parameter(str("layer", i, ".bias"), 1, layer.out);
      layers.push_back(std::move(layer));
      in = layers.back().out;
    }
    clear_caches();
  }

  void clear_caches() {
    train_cache.clear();
    predict_cache.clear();
    last_forward = nullptr;
  }

  void initialise(Rng& rng) {
    for (Layer& layer : layers) {
      if (spec.init == Init::kOrthogonal) {
        detail::init_orthogonal(layer.weight.mutable_value(), rng);
        layer.bias.mutable_value().setZero();
      } else {
        const double bound = 1.0 / std::sqrt(static_cast<double>(layer.in));
        detail::init_uniform(layer.weight.mutable_value(), bound, rng);
        detail::init_uniform(layer.bias.mutable_value(), bound, rng);
      }
    }
  }

  const void* weight_data(Layer& layer) {
    if (!bf16()) return layer.weight.value().data();
    if (layer.weight_bf16_version != layer.weight.version()) {
      layer.weight_bf16.resize(layer.weight.size());
      detail::to_bf16(layer.weight.value().data(), layer.weight_bf16.data(), layer.weight.size());
      layer.weight_bf16_version = layer.weight.version();
    }
    return layer.weight_bf16.data();
  }

  Workspace& workspace(std::map<int64_t, std::unique_ptr<Workspace>>& cache, int64_t batch) {
    auto found = cache.find(batch);
    if (found != cache.end()) return *found->second;
    if (cache.size() >= kMaxCachedBatchSizes) {
      cache.clear();
      if (&cache == &train_cache) last_forward = nullptr;
    }
    auto work = std::make_unique<Workspace>();
    work->batch = batch;
    work->layers.resize(layers.size());
    for (size_t i = 0; i < layers.size(); ++i) {
      const Layer& layer = layers[i];
      LayerWork& lw = work->layers[i];
      GemmDesc d;
      d.m = batch;
      d.n = layer.out;
      d.k = layer.in;
      d.trans_b = true;  // W is stored [out, in]
      d.type = dtype();
      d.max_threads = thread_cap;
      d.bias = true;
      d.activation = layer.activation;
      const bool hidden = i + 1 < layers.size();
      if (bf16() && hidden) d.dst_type = DType::kBf16;
      lw.forward = Gemm(d);
      if (!(bf16() && hidden)) lw.output.resize(batch, layer.out);
      if (bf16()) lw.input_bf16.resize(batch * layer.in);
    }
    return *cache.emplace(batch, std::move(work)).first->second;
  }

  // Runs the layers on `input`; the last layer writes to `final_output` when given (inference).
  void run_forward(Workspace& work, const float* input, float* final_output) {
    if (bf16()) detail::to_bf16(input, work.layers[0].input_bf16.data(), work.batch * spec.input_dim);
    const void* x = bf16() ? static_cast<const void*>(work.layers[0].input_bf16.data()) : input;
    for (size_t i = 0; i < layers.size(); ++i) {
      Layer& layer = layers[i];
      LayerWork& lw = work.layers[i];
      const bool last = i + 1 == layers.size();
      void* out = nullptr;
      if (last) {
        out = final_output ? final_output : lw.output.data();
      } else {
        out = bf16() ? static_cast<void*>(work.layers[i + 1].input_bf16.data()) : lw.output.data();
      }
      lw.forward.run(x, weight_data(layer), layer.bias.value().data(), out);
      x = out;
    }
  }

  // The checks of backward(); returns the workspace of the last forward().
  Workspace& checked_backward_input(const Matrix& grad_output) {
    require(last_forward != nullptr, "Mlp backward: no forward pass to differentiate (call forward first)");
    require(grad_output.rows() == last_forward->batch && grad_output.cols() == spec.output_dim,
            str("Mlp backward: grad_output is ", grad_output.rows(), "x", grad_output.cols(), ", expected ",
                last_forward->batch, "x", spec.output_dim));
    require(grad_output.allFinite(), "Mlp backward: grad_output contains NaN or infinite values");
    return *last_forward;
  }

  // Moves `rows` (ascending) of the activations backward() reads (each layer's input, the last layer's
  // output) to the first rows of the same buffers, in place (row rows[k] >= k, so no source row is
  // overwritten before it is read), and zeroes rows [rows.size(), padded).
  void compact_rows(Workspace& work, const std::vector<int64_t>& rows, int64_t padded) {
    const int64_t kept = static_cast<int64_t>(rows.size());
    auto compact = [&](auto* data, int64_t width) {
      for (int64_t k = 0; k < kept; ++k) {
        const int64_t from = rows[static_cast<size_t>(k)];
        if (from != k) std::memmove(data + k * width, data + from * width, sizeof(*data) * width);
      }
      std::memset(static_cast<void*>(data + kept * width), 0, sizeof(*data) * (padded - kept) * width);
    };
    if (bf16()) {
      for (size_t i = 0; i < layers.size(); ++i) compact(work.layers[i].input_bf16.data(), layers[i].in);
    } else {
      compact(work.input.data(), spec.input_dim);
      for (size_t i = 0; i + 1 < layers.size(); ++i) compact(work.layers[i].output.data(), layers[i].out);
    }
    compact(work.layers.back().output.data(), layers.back().out);
  }

  // The backward pass over the first `rows` rows of the activations cached in `work` (backward() documents
  // it); rows < work.batch runs products of that many rows (the buffers keep their size).
  void run_backward(Workspace& work, const Matrix& grad_output, int64_t rows, GradMode mode,
                    PairRunner* runner) {
    const bool want_params = mode != GradMode::kInputOnly;
    const float* g = grad_output.data();
    for (int i = static_cast<int>(layers.size()) - 1; i >= 0; --i) {
      Layer& layer = layers[i];
      LayerWork& lw = work.layers[i];
      if (bf16()) lw.dz_bf16.resize(work.batch * layer.out);
      lw.dz.resize(work.batch, layer.out);
      const bool bf16_output = bf16() && i + 1 < static_cast<int>(layers.size());
      detail::activation_backward(
          layer.activation, lw.output.data(), bf16_output ? work.layers[i + 1].input_bf16.data() : nullptr, g,
          rows, layer.out, lw.dz.data(), want_params ? layer.bias.mutable_grad().data() : nullptr,
          bf16() ? lw.dz_bf16.data() : nullptr);
      const void* dz = bf16() ? static_cast<const void*>(lw.dz_bf16.data()) : lw.dz.data();
      const bool want_input = i > 0 || mode != GradMode::kParamsOnly;
      const bool narrow = layer.out <= kNarrowLayer;
      Gemm& grad_weight_gemm = rows == work.batch ? lw.grad_weight_gemm : lw.subset_gemms[rows].first;
      Gemm& grad_input_gemm = rows == work.batch ? lw.grad_input_gemm : lw.subset_gemms[rows].second;
      if (want_params && !grad_weight_gemm.valid()) {
        GemmDesc d;  // dW[out, in] += dz^T[out, rows] * x[rows, in]
        d.m = layer.out;
        d.n = layer.in;
        d.k = rows;
        d.trans_a = true;
        d.type = dtype();
        d.max_threads = thread_cap;
        d.accumulate = true;
        grad_weight_gemm = Gemm(d);
      }
      if (want_input && !narrow && !grad_input_gemm.valid()) {
        GemmDesc d;  // dx[rows, in] = dz[rows, out] * W[out, in]
        d.m = rows;
        d.n = layer.in;
        d.k = layer.out;
        d.type = dtype();
        d.max_threads = thread_cap;
        grad_input_gemm = Gemm(d);
      }
      if (want_input) lw.grad_input.resize(work.batch, layer.in);
      auto weight_gradient = [&] {
        const void* x = bf16() ? static_cast<const void*>(lw.input_bf16.data())
                               : (i == 0 ? work.input.data() : work.layers[i - 1].output.data());
        grad_weight_gemm.run(dz, x, nullptr, layer.weight.mutable_grad().data());
      };
      auto input_gradient = [&] {
        if (!narrow) {
          grad_input_gemm.run(dz, weight_data(layer), nullptr, lw.grad_input.data());
          return;
        }
        const Matrix& w = layer.weight.value();  // fp32 master weights, also in bf16 mode
        for (int64_t r = 0; r < rows; ++r) {
          auto out = lw.grad_input.row(r);
          out = lw.dz(r, 0) * w.row(0);
          for (int k = 1; k < layer.out; ++k) out += lw.dz(r, k) * w.row(k);
        }
      };
      // The two products read the same dz and write different outputs: independent.
      if (want_params && want_input && runner) {
        runner->run_pair(JobRef::to(weight_gradient), JobRef::to(input_gradient));
      } else {
        if (want_params) weight_gradient();
        if (want_input) input_gradient();
      }
      if (!want_input) break;
      g = lw.grad_input.data();
    }
  }

  void check_input(const Matrix& input, const char* what) const {
    require(input.rows() > 0, str("Mlp ", what, ": empty batch"));
    require(input.cols() == spec.input_dim,
            str("Mlp ", what, ": input has ", input.cols(), " columns, the net (", spec.describe(),
                ") expects ", spec.input_dim));
    require(input.allFinite(), str("Mlp ", what, ": input contains NaN or infinite values"));
  }
};

Mlp::Mlp(const MlpSpec& spec, Rng& rng, Precision precision) : impl_(std::make_unique<Impl>()) {
  impl_->build(spec, precision);
  impl_->initialise(rng);
}

Mlp::~Mlp() = default;
Mlp::Mlp(Mlp&&) noexcept = default;
Mlp& Mlp::operator=(Mlp&&) noexcept = default;

Mlp::Mlp(const Mlp& other) : impl_(std::make_unique<Impl>()) {
  impl_->build(other.spec(), other.precision());
  impl_->thread_cap = other.impl_->thread_cap;
  copy_from(other);
}

Mlp& Mlp::operator=(const Mlp& other) {
  if (this != &other) {
    if (!impl_) impl_ = std::make_unique<Impl>();
    impl_->build(other.spec(), other.precision());
    impl_->thread_cap = other.impl_->thread_cap;
    copy_from(other);
  }
  return *this;
}

const MlpSpec& Mlp::spec() const { return impl_->spec; }

void Mlp::set_max_threads(int threads) {
  require(threads >= 0, str("Mlp set_max_threads: must be >= 0, got ", threads));
  if (threads == impl_->thread_cap) return;
  impl_->thread_cap = threads;
  impl_->clear_caches();
}

int Mlp::max_threads() const { return impl_->thread_cap; }
Precision Mlp::precision() const { return impl_->precision; }

const Matrix& Mlp::forward(const Matrix& input) {
  impl_->check_input(input, "forward");
  Impl::Workspace& work = impl_->workspace(impl_->train_cache, input.rows());
  if (impl_->bf16()) {
    impl_->run_forward(work, input.data(), nullptr);  // its bf16 copy is what the weight gradient uses
  } else {
    work.input = input;  // kept for the first layer's weight gradient
    impl_->run_forward(work, work.input.data(), nullptr);
  }
  impl_->last_forward = &work;
  return work.layers.back().output;
}

void Mlp::predict(const Matrix& input, Matrix& output) {
  impl_->check_input(input, "predict");
  Impl::Workspace& work = impl_->workspace(impl_->predict_cache, input.rows());
  output.resize(input.rows(), impl_->spec.output_dim);
  impl_->run_forward(work, input.data(), output.data());
}

Matrix Mlp::predict(const Matrix& input) {
  Matrix output;
  predict(input, output);
  return output;
}

const Matrix& Mlp::backward(const Matrix& grad_output, GradMode mode, PairRunner* runner) {
  Impl& im = *impl_;
  Impl::Workspace& work = im.checked_backward_input(grad_output);
  im.run_backward(work, grad_output, work.batch, mode, runner);
  if (mode == GradMode::kParamsOnly) return im.empty;
  return work.layers[0].grad_input;
}

void Mlp::backward_params_skipping_zero_rows(const Matrix& grad_output) {
  Impl& im = *impl_;
  Impl::Workspace& work = im.checked_backward_input(grad_output);
  std::vector<int64_t> rows;
  rows.reserve(static_cast<size_t>(work.batch));
  for (int64_t r = 0; r < work.batch; ++r)
    if ((grad_output.row(r).array() != 0.0f).any()) rows.push_back(r);
  const int64_t kept = static_cast<int64_t>(rows.size());
  if (kept == 0) return;  // every parameter gradient of this pass is exactly zero
  // Nearly every row kept: moving the rows would cost more than the products save.
  if (kept * 10 > work.batch * 9) {
    im.run_backward(work, grad_output, work.batch, GradMode::kParamsOnly, nullptr);
    return;
  }
  // Row counts rounded up to a 1/16 step of their power of two, so the products of few shapes are built; the
  // padding rows carry zero gradient.
  int64_t step = 256;
  while (step * 32 <= kept) step *= 2;
  const int64_t padded = std::min(work.batch, (kept + step - 1) / step * step);
  im.subset_grad.setZero(padded, im.spec.output_dim);
  for (int64_t k = 0; k < kept; ++k) im.subset_grad.row(k) = grad_output.row(rows[static_cast<size_t>(k)]);
  im.compact_rows(work, rows, padded);
  im.last_forward = nullptr;  // the cache no longer holds that forward's rows in place
  im.run_backward(work, im.subset_grad, padded, GradMode::kParamsOnly, nullptr);
}

void Mlp::zero_grad() {
  for (auto& layer : impl_->layers) {
    layer.weight.zero_grad();
    layer.bias.zero_grad();
  }
}

void Mlp::release_workspaces() { impl_->clear_caches(); }

std::vector<Parameter*> Mlp::parameters() {
  std::vector<Parameter*> out;
  for (auto& layer : impl_->layers) {
    out.push_back(&layer.weight);
    out.push_back(&layer.bias);
  }
  return out;
}

std::vector<const Parameter*> Mlp::parameters() const {
  std::vector<const Parameter*> out;
  for (const auto& layer : impl_->layers) {
    out.push_back(&layer.weight);
    out.push_back(&layer.bias);
  }
  return out;
}

void Mlp::copy_from(const Mlp& other) {
  require(other.spec() == spec(),
          str("Mlp copy_from: spec mismatch (", other.spec().describe(), " vs ", spec().describe(), ")"));
  auto mine = parameters();
  auto theirs = other.parameters();
  for (size_t i = 0; i < mine.size(); ++i) mine[i]->mutable_value() = theirs[i]->value();
}

void Mlp::polyak_from(const Mlp& other, float tau) {
  require(other.spec() == spec(),
          str("Mlp polyak_from: spec mismatch (", other.spec().describe(), " vs ", spec().describe(), ")"));
  require(tau >= 0.0f && tau <= 1.0f, str("Mlp polyak_from: tau must be in [0, 1], got ", tau));
  auto mine = parameters();
  auto theirs = other.parameters();
  for (size_t i = 0; i < mine.size(); ++i) {
    Matrix& target = mine[i]->mutable_value();
    target = tau * theirs[i]->value() + (1.0f - tau) * target;
  }
}

}  // namespace surf::nn
