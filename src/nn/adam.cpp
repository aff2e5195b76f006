// GCC 12 reports a false -Wmaybe-uninitialized inside its own AVX-512 intrinsic headers (_mm512_sqrt_ps).
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

#include "surf/nn/adam.h"

#include <algorithm>
#include <cmath>

#if defined(__AVX512F__) || (defined(__AVX2__) && defined(__FMA__))
#include <immintrin.h>
#endif

#include "surf/common/check.h"
#include "surf/nn/serialize.h"

namespace surf::nn {

void AdamConfig::validate() const {
  require(std::isfinite(lr) && lr > 0.0f, str("Adam lr must be > 0, got ", lr));
  require(beta1 >= 0.0f && beta1 < 1.0f, str("Adam beta1 must be in [0, 1), got ", beta1));
  require(beta2 >= 0.0f && beta2 < 1.0f, str("Adam beta2 must be in [0, 1), got ", beta2));
  require(eps > 0.0f, str("Adam eps must be > 0, got ", eps));
}

Adam::Adam(std::vector<Parameter*> parameters, const AdamConfig& config)
    : parameters_(std::move(parameters)), config_(config) {
  config_.validate();
  require(!parameters_.empty(), "Adam: empty parameter list");
  for (Parameter* p : parameters_) {
    require(p != nullptr, "Adam: null parameter");
    first_moment_.push_back(Matrix::Zero(p->value().rows(), p->value().cols()));
    second_moment_.push_back(Matrix::Zero(p->value().rows(), p->value().cols()));
  }
}

void Adam::set_lr(float lr) {
  require(std::isfinite(lr) && lr > 0.0f, str("Adam lr must be > 0, got ", lr));
  config_.lr = lr;
}

void Adam::zero_grad() {
  for (Parameter* p : parameters_) p->zero_grad();
}

void Adam::step() {
  begin_step();
  apply_step(0, parameters_.size());
}

void Adam::begin_step() {
  for (Parameter* p : parameters_) {
    require(p->grad().allFinite(), str("Adam: gradient of '", p->name(), "' is not finite"));
  }
  ++steps_;
}

void Adam::apply_step(size_t begin, size_t end) {
  require(begin <= end && end <= parameters_.size(),
          str("Adam apply_step: range [", begin, ", ", end, ") outside [0, ", parameters_.size(), ")"));
  require(steps_ > 0, "Adam apply_step: begin_step() first");
  // PyTorch: p -= lr / (1 - b1^t) * m / (sqrt(v) / sqrt(1 - b2^t) + eps).
  const double t = static_cast<double>(steps_);
  const float step_size = static_cast<float>(config_.lr / (1.0 - std::pow(double(config_.beta1), t)));
  const float inv_sqrt_bc2 = static_cast<float>(1.0 / std::sqrt(1.0 - std::pow(double(config_.beta2), t)));
  const float b1 = config_.beta1, b2 = config_.beta2, eps = config_.eps;
  for (size_t i = begin; i < end; ++i) {
    const float* g = parameters_[i]->grad().data();
    float* value = parameters_[i]->mutable_value().data();
    float* m = first_moment_[i].data();
    float* v = second_moment_[i].data();
    const int64_t n = parameters_[i]->size();
    int64_t j = 0;
#if defined(__AVX512F__)
    // GCC does not vectorise the scalar loop below (std::sqrt keeps errno semantics): it took 22 % of a small
    // SAC update. The same IEEE operations, 16 lanes at a time.
    const __m512 vb1 = _mm512_set1_ps(b1), vb1c = _mm512_set1_ps(1.0f - b1);
    const __m512 vb2 = _mm512_set1_ps(b2), vb2c = _mm512_set1_ps(1.0f - b2);
    const __m512 vstep = _mm512_set1_ps(step_size), vbc2 = _mm512_set1_ps(inv_sqrt_bc2);
    const __m512 veps = _mm512_set1_ps(eps);
    for (; j + 16 <= n; j += 16) {
      const __m512 gj = _mm512_loadu_ps(g + j);
      const __m512 mj = _mm512_add_ps(_mm512_mul_ps(vb1, _mm512_loadu_ps(m + j)), _mm512_mul_ps(vb1c, gj));
      const __m512 vj = _mm512_add_ps(_mm512_mul_ps(vb2, _mm512_loadu_ps(v + j)),
                                      _mm512_mul_ps(_mm512_mul_ps(vb2c, gj), gj));
      const __m512 denom = _mm512_add_ps(_mm512_mul_ps(_mm512_sqrt_ps(vj), vbc2), veps);
      const __m512 update = _mm512_div_ps(_mm512_mul_ps(vstep, mj), denom);
      _mm512_storeu_ps(m + j, mj);
      _mm512_storeu_ps(v + j, vj);
      _mm512_storeu_ps(value + j, _mm512_sub_ps(_mm512_loadu_ps(value + j), update));
    }
#elif defined(__AVX2__) && defined(__FMA__)
    // The AVX2 form of the scalar loop below exactly as GCC compiles it with -march=native (it contracts
    // b1 * m + (1 - b1) * g, b2 * v + (1 - b2) * g * g and sqrt(v) * c + eps into FMAs), 8 lanes at a time:
    // the scalar loop was 5 % of a fast-preset SAC update on this AVX2 machine. Bit-identical results.
    const __m256 vb1 = _mm256_set1_ps(b1), vb1c = _mm256_set1_ps(1.0f - b1);
    const __m256 vb2 = _mm256_set1_ps(b2), vb2c = _mm256_set1_ps(1.0f - b2);
    const __m256 vstep = _mm256_set1_ps(step_size), vbc2 = _mm256_set1_ps(inv_sqrt_bc2);
    const __m256 veps = _mm256_set1_ps(eps);
    for (; j + 8 <= n; j += 8) {
      const __m256 gj = _mm256_loadu_ps(g + j);
      const __m256 mj = _mm256_fmadd_ps(vb1, _mm256_loadu_ps(m + j), _mm256_mul_ps(vb1c, gj));
      const __m256 vj = _mm256_fmadd_ps(vb2, _mm256_loadu_ps(v + j), _mm256_mul_ps(_mm256_mul_ps(vb2c, gj), gj));
      const __m256 denom = _mm256_fmadd_ps(_mm256_sqrt_ps(vj), vbc2, veps);
      const __m256 update = _mm256_div_ps(_mm256_mul_ps(vstep, mj), denom);
      _mm256_storeu_ps(m + j, mj);
      _mm256_storeu_ps(v + j, vj);
      _mm256_storeu_ps(value + j, _mm256_sub_ps(_mm256_loadu_ps(value + j), update));
    }
#endif
    for (; j < n; ++j) {
      m[j] = b1 * m[j] + (1.0f - b1) * g[j];
      v[j] = b2 * v[j] + (1.0f - b2) * g[j] * g[j];
      value[j] -= step_size * m[j] / (std::sqrt(v[j]) * inv_sqrt_bc2 + eps);
    }
  }
}

void Adam::write(BinaryWriter& out) const {
  out.text("optimizer", "adam");
  out.f32("lr", config_.lr);
  out.f32("beta1", config_.beta1);
  out.f32("beta2", config_.beta2);
  out.f32("eps", config_.eps);
  out.i64("steps", steps_);
  out.u64("num_parameters", parameters_.size());
  for (size_t i = 0; i < parameters_.size(); ++i) {
    out.matrix("m", first_moment_[i]);
    out.matrix("v", second_moment_[i]);
  }
}

void Adam::read(BinaryReader& in) {
  if (in.text("optimizer") != "adam") throw std::runtime_error("checkpoint: optimiser is not Adam");
  AdamConfig config;
  config.lr = in.f32("lr");
  config.beta1 = in.f32("beta1");
  config.beta2 = in.f32("beta2");
  config.eps = in.f32("eps");
  config.validate();
  const int64_t steps = in.i64("steps");
  if (steps < 0) throw std::runtime_error("checkpoint: negative Adam step count");
  const uint64_t count = in.u64("num_parameters");
  if (count != parameters_.size()) {
    throw std::runtime_error(
        str("checkpoint: Adam state has ", count, " parameters, this optimiser has ", parameters_.size()));
  }
  std::vector<Matrix> m(count), v(count);
  for (size_t i = 0; i < count; ++i) {
    const Matrix& shape = parameters_[i]->value();
    in.matrix("m", m[i], shape.rows(), shape.cols());
    in.matrix("v", v[i], shape.rows(), shape.cols());
  }
  // Commit only after everything was read, so a bad file leaves the optimiser unchanged.
  first_moment_ = std::move(m);
  second_moment_ = std::move(v);
  steps_ = steps;
  config_ = config;
}

}  // namespace surf::nn
