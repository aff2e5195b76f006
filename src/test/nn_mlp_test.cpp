// Mlp forward/backward against an independent double-precision reference and central finite differences.
// GCC 12 reports a false -Wmaybe-uninitialized inside Eigen's AVX-512 double reductions used below.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <gtest/gtest.h>

#include <cmath>
#include <thread>

#include "surf/nn/loss.h"
#include "surf/nn/mlp.h"

namespace surf::nn {
namespace {

using MatrixD = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

double act(Activation a, double z) {
  switch (a) {
    case Activation::kIdentity:
      return z;
    case Activation::kRelu:
      return z > 0 ? z : 0.0;
    case Activation::kLeakyRelu:
      return z > 0 ? z : 0.01 * z;
    case Activation::kTanh:
      return std::tanh(z);
  }
  return 0;
}

// Plain double forward from a list of (W, b) pairs: the reference the analytic gradients are checked against.
struct Reference {
  MlpSpec spec;
  std::vector<MatrixD> params;  // W0, b0, W1, b1, ...
  explicit Reference(const Mlp& net) : spec(net.spec()) {
    for (const Parameter* p : net.parameters()) params.push_back(p->value().cast<double>());
  }
  MatrixD forward(const MatrixD& x) const {
    MatrixD h = x;
    const int layers = spec.num_layers();
    for (int l = 0; l < layers; ++l) {
      MatrixD z = h * params[2 * l].transpose();
      z.rowwise() += params[2 * l + 1].row(0);
      const Activation a = l + 1 < layers ? spec.hidden_activation : spec.output_activation;
      h = z.unaryExpr([a](double v) { return act(a, v); });
    }
    return h;
  }
  // L = sum(output .* weights)
  double loss(const MatrixD& x, const MatrixD& weights) const {
    return (forward(x).array() * weights.array()).sum();
  }
};

Matrix random_matrix(int rows, int cols, Rng& rng, double scale = 1.0) {
  Matrix m(rows, cols);
  for (int i = 0; i < m.size(); ++i) m.data()[i] = static_cast<float>(rng.normal(0.0, scale));
  return m;
}

MlpSpec make_spec(Activation hidden, Activation output, Init init = Init::kOrthogonal) {
  MlpSpec spec;
  spec.input_dim = 7;
  spec.hidden = {16, 12};
  spec.output_dim = 3;
  spec.hidden_activation = hidden;
  spec.output_activation = output;
  spec.init = init;
  return spec;
}

// Checks every parameter gradient of `net` (after its backward of L = sum(output .* w) on x) against central
// differences of the double reference (h = 1e-6), relative to each gradient's overall scale.
void check_parameter_gradients(Mlp& net, const Matrix& x, const Matrix& w, double rel_tol,
                               const std::string& what) {
  Reference ref(net);
  const MatrixD xd = x.cast<double>(), wd = w.cast<double>();
  const double h = 1e-6;
  auto params = net.parameters();
  for (size_t p = 0; p < params.size(); ++p) {
    const Matrix& analytic = params[p]->grad();
    MatrixD numeric(analytic.rows(), analytic.cols());
    for (int i = 0; i < numeric.size(); ++i) {
      const double saved = ref.params[p].data()[i];
      ref.params[p].data()[i] = saved + h;
      const double up = ref.loss(xd, wd);
      ref.params[p].data()[i] = saved - h;
      const double down = ref.loss(xd, wd);
      ref.params[p].data()[i] = saved;
      numeric.data()[i] = (up - down) / (2 * h);
    }
    const double scale = std::max(1e-3, numeric.cwiseAbs().maxCoeff());
    const double error = (analytic.cast<double>() - numeric).cwiseAbs().maxCoeff();
    EXPECT_LT(error / scale, rel_tol) << params[p]->name() << " " << what;
  }
}

// Checks every parameter gradient entry and the input gradient against central differences of the double
// reference (h = 1e-6), with tolerance rel_tol relative to the gradient's overall scale.
void check_gradients(Precision precision, Activation hidden, Activation output, double rel_tol) {
  Rng rng(42);
  Mlp net(make_spec(hidden, output), rng, precision);
  const int batch = 9;
  const Matrix x = random_matrix(batch, 7, rng);
  const Matrix w = random_matrix(batch, 3, rng);
  net.zero_grad();
  net.forward(x);
  const Matrix input_grad = net.backward(w, GradMode::kAll);

  check_parameter_gradients(net, x, w, rel_tol, to_string(precision));
  Reference ref(net);
  const MatrixD xd = x.cast<double>(), wd = w.cast<double>();
  const double h = 1e-6;
  MatrixD numeric_input(batch, 7);
  MatrixD xp = xd;
  for (int i = 0; i < xp.size(); ++i) {
    const double saved = xp.data()[i];
    xp.data()[i] = saved + h;
    const double up = ref.loss(xp, wd);
    xp.data()[i] = saved - h;
    const double down = ref.loss(xp, wd);
    xp.data()[i] = saved;
    numeric_input.data()[i] = (up - down) / (2 * h);
  }
  const double scale = numeric_input.cwiseAbs().maxCoeff();
  EXPECT_LT((input_grad.cast<double>() - numeric_input).cwiseAbs().maxCoeff() / scale, rel_tol);
}

const Activation kAllHidden[] = {Activation::kIdentity, Activation::kRelu, Activation::kLeakyRelu,
                                 Activation::kTanh};

TEST(MlpTest, Fp32GradientsMatchFiniteDifferences) {
  for (Activation hidden : kAllHidden) {
    for (Activation output : {Activation::kIdentity, Activation::kTanh}) {
      SCOPED_TRACE(to_string(hidden) + "/" + to_string(output));
      check_gradients(Precision::kFp32, hidden, output, 1e-4);
    }
  }
}

TEST(MlpTest, Bf16GradientsMatchFiniteDifferencesLoosely) {
  if (!cpu_supports_bf16()) GTEST_SKIP() << "no bf16 on this CPU";
  for (Activation hidden : kAllHidden) {
    SCOPED_TRACE(to_string(hidden));
    check_gradients(Precision::kBf16, hidden, Activation::kTanh, 4e-2);
  }
}

TEST(MlpTest, ForwardMatchesReferenceAndPredictDoesNotDisturbCache) {
  Rng rng(3);
  Mlp net(make_spec(Activation::kLeakyRelu, Activation::kTanh, Init::kTorchDefault), rng, Precision::kFp32);
  const Matrix x = random_matrix(5, 7, rng);
  const Matrix y = net.forward(x);
  const MatrixD expected = Reference(net).forward(x.cast<double>());
  EXPECT_LT((y.cast<double>() - expected).cwiseAbs().maxCoeff(), 1e-5);
  // An inference pass of another batch must leave the training cache (and so backward) intact.
  const Matrix other = random_matrix(11, 7, rng);
  const Matrix predicted = net.predict(other);
  EXPECT_LT((predicted.cast<double>() - Reference(net).forward(other.cast<double>())).cwiseAbs().maxCoeff(),
            1e-5);
  const Matrix w = random_matrix(5, 3, rng);
  net.zero_grad();
  const Matrix g1 = net.backward(w);
  net.zero_grad();
  net.forward(x);
  const Matrix g2 = net.backward(w);
  EXPECT_TRUE(g1.isApprox(g2));
}

TEST(MlpTest, BackwardAccumulatesAndModesAgree) {
  Rng rng(5);
  Mlp net(make_spec(Activation::kRelu, Activation::kIdentity), rng, Precision::kFp32);
  const Matrix x = random_matrix(6, 7, rng);
  const Matrix w = random_matrix(6, 3, rng);
  net.zero_grad();
  net.forward(x);
  const Matrix full = net.backward(w, GradMode::kAll);
  const Matrix once = net.parameters()[0]->grad();
  EXPECT_GT(once.norm(), 0.0f);
  net.forward(x);
  net.backward(w, GradMode::kParamsOnly);
  EXPECT_TRUE(net.parameters()[0]->grad().isApprox(2.0f * once));
  net.zero_grad();
  net.forward(x);
  const Matrix input_only = net.backward(w, GradMode::kInputOnly);
  EXPECT_TRUE(input_only.isApprox(full));
  EXPECT_EQ(net.parameters()[0]->grad().norm(), 0.0f);  // kInputOnly leaves parameter gradients alone
}

// Zeroes the rows r of `w` with keep(r) false.
template <class Keep>
Matrix with_zero_rows(Matrix w, Keep keep) {
  for (int64_t r = 0; r < w.rows(); ++r)
    if (!keep(r)) w.row(r).setZero();
  return w;
}

TEST(MlpTest, SkippingZeroRowsMatchesFiniteDifferences) {
  // The parameter gradients of L = sum(output .* w) with 2 of every 3 rows of w zero, against the double
  // reference's central differences (the same check as check_gradients, parameters only).
  for (Activation hidden : kAllHidden) {
    SCOPED_TRACE(to_string(hidden));
    Rng rng(43);
    Mlp net(make_spec(hidden, Activation::kTanh), rng, Precision::kFp32);
    const int batch = 30;
    const Matrix x = random_matrix(batch, 7, rng);
    const Matrix w = with_zero_rows(random_matrix(batch, 3, rng), [](int64_t r) { return r % 3 == 1; });
    net.zero_grad();
    net.forward(x);
    net.backward_params_skipping_zero_rows(w);
    check_parameter_gradients(net, x, w, 1e-4, "skipping zero rows");
  }
}

TEST(MlpTest, SkippingZeroRowsEqualsTheFullBackward) {
  // At a size where the products run on oneDNN, in both precisions: the same parameter gradients as
  // backward(kParamsOnly) up to the summation order; several kept fractions (several subset shapes), each
  // accumulated twice; then > 90 % kept (bitwise the full backward) and nothing kept (no change).
  for (Precision precision : {Precision::kFp32, Precision::kBf16}) {
    if (precision == Precision::kBf16 && !cpu_supports_bf16()) continue;
    SCOPED_TRACE(to_string(precision));
    MlpSpec spec = make_spec(Activation::kRelu, Activation::kIdentity);
    spec.input_dim = 30;
    spec.hidden = {64, 64};
    spec.output_dim = 1;
    Rng rng(8);
    Mlp full(spec, rng, precision);
    Mlp skipping(full);
    const int batch = 3000;
    const Matrix x = random_matrix(batch, 30, rng);
    const double tolerance = precision == Precision::kFp32 ? 1e-5 : 1e-3;
    for (int every : {2, 3, 7}) {
      SCOPED_TRACE(every);
      const Matrix w =
          with_zero_rows(random_matrix(batch, 1, rng), [every](int64_t r) { return r % every == 0; });
      full.zero_grad();
      skipping.zero_grad();
      for (int repeat = 0; repeat < 2; ++repeat) {
        full.forward(x);
        full.backward(w, GradMode::kParamsOnly);
        skipping.forward(x);
        skipping.backward_params_skipping_zero_rows(w);
      }
      for (size_t i = 0; i < full.parameters().size(); ++i) {
        const Matrix& a = full.parameters()[i]->grad();
        const Matrix& b = skipping.parameters()[i]->grad();
        EXPECT_GT(a.norm(), 0.0f);
        EXPECT_LT((a - b).cwiseAbs().maxCoeff() / a.cwiseAbs().maxCoeff(), tolerance) << "parameter " << i;
      }
    }
    const Matrix nearly_all =
        with_zero_rows(random_matrix(batch, 1, rng), [](int64_t r) { return r % 20 != 0; });
    full.zero_grad();
    skipping.zero_grad();
    full.forward(x);
    full.backward(nearly_all, GradMode::kParamsOnly);
    skipping.forward(x);
    skipping.backward_params_skipping_zero_rows(nearly_all);
    for (size_t i = 0; i < full.parameters().size(); ++i)
      EXPECT_EQ(full.parameters()[i]->grad(), skipping.parameters()[i]->grad()) << "parameter " << i;
    skipping.forward(x);
    skipping.backward_params_skipping_zero_rows(Matrix::Zero(batch, 1));
    for (size_t i = 0; i < full.parameters().size(); ++i)
      EXPECT_EQ(full.parameters()[i]->grad(), skipping.parameters()[i]->grad()) << "parameter " << i;
    EXPECT_THROW(skipping.backward_params_skipping_zero_rows(Matrix::Zero(batch - 1, 1)),
                 std::invalid_argument);
    // A pass that skipped rows spends the forward's cache (its rows were moved): another backward is refused.
    skipping.forward(x);
    skipping.backward_params_skipping_zero_rows(
        with_zero_rows(Matrix::Ones(batch, 1), [](int64_t r) { return r < 10; }));
    EXPECT_THROW(skipping.backward(Matrix::Ones(batch, 1)), std::invalid_argument);
  }
}

// Runs the second job on a new thread while the first runs here, and counts the calls.
class ThreadPairRunner : public PairRunner {
 public:
  int calls = 0;
  void run_pair(JobRef first, JobRef second) override {
    ++calls;
    std::thread worker([&] { second(); });
    first();
    worker.join();
  }
};

TEST(MlpTest, BackwardWithPairRunnerIsBitIdentical) {
  for (Precision precision : {Precision::kFp32, Precision::kBf16}) {
    if (precision == Precision::kBf16 && !cpu_supports_bf16()) continue;
    MlpSpec spec = make_spec(Activation::kLeakyRelu, Activation::kTanh);
    spec.hidden = {40, 32};  // wide enough for product input gradients; the 3-wide output layer uses the loop
    Rng rng(6);
    Mlp a(spec, rng, precision);
    Mlp b(a);
    const Matrix x = random_matrix(9, 7, rng), w = random_matrix(9, 3, rng);
    ThreadPairRunner runner;
    for (GradMode mode : {GradMode::kAll, GradMode::kParamsOnly, GradMode::kInputOnly}) {
      a.zero_grad();
      b.zero_grad();
      a.forward(x);
      b.forward(x);
      const Matrix ga = a.backward(w, mode), gb = b.backward(w, mode, &runner);
      EXPECT_EQ(ga, gb);
      for (size_t i = 0; i < a.parameters().size(); ++i)
        EXPECT_EQ(a.parameters()[i]->grad(), b.parameters()[i]->grad()) << "parameter " << i;
    }
    // kAll: 3 layers with both products; kParamsOnly: the first layer has none; kInputOnly: no weight products.
    EXPECT_EQ(runner.calls, 3 + 2);
  }
}

TEST(MlpTest, Bf16ForwardCloseToFp32) {
  if (!cpu_supports_bf16()) GTEST_SKIP() << "no bf16 on this CPU";
  Rng rng(8);
  MlpSpec spec = make_spec(Activation::kRelu, Activation::kIdentity);
  spec.hidden = {256, 256};
  Mlp fp32(spec, rng, Precision::kFp32);
  Rng rng2(8);
  Mlp bf16(spec, rng2, Precision::kBf16);
  EXPECT_EQ(bf16.precision(), Precision::kBf16);
  const Matrix x = random_matrix(64, 7, rng);
  const Matrix a = fp32.predict(x), b = bf16.predict(x);
  const double rel = (a - b).norm() / a.norm();
  EXPECT_LT(rel, 2e-2);
  EXPECT_GT(rel, 0.0);  // really ran in reduced precision
}

TEST(MlpTest, InitSchemes) {
  Rng rng(1);
  MlpSpec spec = make_spec(Activation::kRelu, Activation::kIdentity, Init::kOrthogonal);
  Mlp net(spec, rng, Precision::kFp32);
  for (const Parameter* p : net.parameters()) {
    const Matrix& v = p->value();
    if (v.rows() == 1) {
      EXPECT_EQ(v.norm(), 0.0f) << p->name();
      continue;
    }
    const Matrix gram = v.rows() <= v.cols() ? Matrix(v * v.transpose()) : Matrix(v.transpose() * v);
    EXPECT_LT((gram - Matrix::Identity(gram.rows(), gram.cols())).cwiseAbs().maxCoeff(), 1e-5) << p->name();
  }
  spec.init = Init::kTorchDefault;
  Mlp torch(spec, rng, Precision::kFp32);
  const auto tp = torch.parameters();
  for (size_t l = 0; l < tp.size(); l += 2) {
    const double bound = 1.0 / std::sqrt(static_cast<double>(tp[l]->value().cols()));
    for (size_t k : {l, l + 1}) {
      EXPECT_LE(tp[k]->value().cwiseAbs().maxCoeff(), bound);
      EXPECT_GT(tp[k]->value().cwiseAbs().maxCoeff(), 0.5 * bound);  // spread over the range, not all zero
    }
  }
}

TEST(MlpTest, SameSeedSameWeights) {
  const MlpSpec spec = make_spec(Activation::kTanh, Activation::kIdentity);
  Rng a(99), b(99), c(100);
  Mlp na(spec, a), nb(spec, b), nc(spec, c);
  EXPECT_EQ(na.parameters()[2]->value(), nb.parameters()[2]->value());
  EXPECT_NE(na.parameters()[2]->value(), nc.parameters()[2]->value());
}

TEST(MlpTest, CopyAndPolyak) {
  const MlpSpec spec = make_spec(Activation::kRelu, Activation::kIdentity);
  Rng rng(4);
  Mlp a(spec, rng, Precision::kFp32), b(spec, rng, Precision::kFp32);
  const Matrix a0 = a.parameters()[0]->value(), b0 = b.parameters()[0]->value();
  b.polyak_from(a, 0.25f);
  EXPECT_TRUE(b.parameters()[0]->value().isApprox(0.25f * a0 + 0.75f * b0));
  b.copy_from(a);
  EXPECT_EQ(b.parameters()[0]->value(), a0);
  Mlp copy(a);
  Rng probe(6);
  const Matrix x = random_matrix(4, 7, probe);
  EXPECT_EQ(copy.predict(x), a.predict(x));
  MlpSpec other = spec;
  other.hidden = {16, 13};
  Mlp c(other, rng);
  EXPECT_THROW(c.copy_from(a), std::invalid_argument);
}

TEST(MlpTest, ReleaseWorkspacesKeepsWeights) {
  Rng rng(12);
  Mlp net(make_spec(Activation::kRelu, Activation::kIdentity), rng, Precision::kFp32);
  const Matrix x = random_matrix(8, 7, rng);
  const Matrix before = net.predict(x);
  net.forward(x);
  net.release_workspaces();
  EXPECT_THROW(net.backward(Matrix::Zero(8, 3)), std::invalid_argument);  // the cache is gone
  EXPECT_EQ(net.predict(x), before);
}

TEST(MlpTest, BadInputIsAClearError) {
  Rng rng(2);
  Mlp net(make_spec(Activation::kRelu, Activation::kIdentity), rng, Precision::kFp32);
  EXPECT_THROW(net.forward(Matrix::Zero(4, 6)), std::invalid_argument);
  EXPECT_THROW(net.backward(Matrix::Zero(4, 3)), std::invalid_argument);  // no forward yet
  Matrix nan = Matrix::Zero(4, 7);
  nan(1, 2) = std::nanf("");
  EXPECT_THROW(net.forward(nan), std::invalid_argument);
  net.forward(Matrix::Zero(4, 7));
  EXPECT_THROW(net.backward(Matrix::Zero(5, 3)), std::invalid_argument);
  MlpSpec bad = make_spec(Activation::kRelu, Activation::kRelu);
  EXPECT_THROW(Mlp(bad, rng), std::invalid_argument);
  bad = make_spec(Activation::kRelu, Activation::kIdentity);
  bad.hidden = {0};
  EXPECT_THROW(Mlp(bad, rng), std::invalid_argument);
  EXPECT_THROW(parse_precision("fp16"), std::invalid_argument);
}

TEST(LossTest, MseGradientMatchesFiniteDifferences) {
  Rng rng(7);
  const Matrix p = random_matrix(5, 2, rng), t = random_matrix(5, 2, rng);
  Matrix grad;
  const double loss = mse_loss(p, t, &grad);
  EXPECT_NEAR(loss, (p - t).cast<double>().squaredNorm() / 10.0, 1e-9);
  for (int i = 0; i < p.size(); ++i) {
    Matrix up = p, down = p;
    up.data()[i] += 1e-3f;
    down.data()[i] -= 1e-3f;
    const double numeric = (mse_loss(up, t) - mse_loss(down, t)) / 2e-3;
    EXPECT_NEAR(grad.data()[i], numeric, 1e-3);
  }
  EXPECT_THROW(mse_loss(p, Matrix::Zero(5, 3)), std::invalid_argument);
}

}  // namespace
}  // namespace surf::nn
