// Morse network (docs/ppe.md §2): gradients against finite differences of an independent double reference,
// the coverage contract after training, determinism and checkpoints.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"  // GCC 12 false positive in Eigen's double reductions
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "surf/nn/serialize.h"
#include "surf/reward/morse_network.h"

namespace surf::reward {
namespace {

using MatrixD = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

MorseConfig small_config() {
  MorseConfig c;
  c.obs_dim = 3;
  c.action_dim = 2;
  c.hidden = {16, 12};
  c.hidden_activation = nn::Activation::kTanh;  // smooth, so central differences are exact to O(h^2)
  c.precision = nn::Precision::kFp32;
  return c;
}

// f(x) in double from the net's weights, and M / L built on it independently of the code under test.
struct Reference {
  MorseConfig config;
  std::vector<MatrixD> params;
  explicit Reference(MorseNetwork& morse) : config(morse.config()) {
    for (const nn::Parameter* p : morse.net().parameters()) params.push_back(p->value().cast<double>());
  }
  MatrixD f(const MatrixD& x) const {
    MatrixD h = x;
    const int layers = static_cast<int>(params.size() / 2);
    for (int l = 0; l < layers; ++l) {
      MatrixD z = h * params[2 * l].transpose();
      z.rowwise() += params[2 * l + 1].row(0);
      if (l + 1 < layers) {
        if (config.hidden_activation == nn::Activation::kTanh) {
          z = z.array().tanh().matrix();
        } else {
          z = z.array().max(0.0).matrix();
        }
      }
      h = z;
    }
    return h;
  }
  Eigen::VectorXd kernel(const MatrixD& x) const {
    const MatrixD d = f(x) - x.rightCols(config.action_dim);
    return (-0.5 * config.lambda * d.rowwise().squaredNorm().array()).exp().matrix();
  }
  double loss(const MatrixD& pos, const MatrixD& neg) const {
    return -kernel(pos).array().log().mean() + kernel(neg).mean();
  }
};

Matrix random_rows(int rows, int cols, Rng& rng, double scale = 1.0) {
  Matrix m(rows, cols);
  for (int i = 0; i < m.size(); ++i) m.data()[i] = static_cast<float>(rng.normal(0.0, scale));
  return m;
}

double relative_error(const MatrixD& analytic, const MatrixD& numeric) {
  const double scale = std::max(1e-6, numeric.cwiseAbs().maxCoeff());
  return (analytic - numeric).cwiseAbs().maxCoeff() / scale;
}

TEST(MorseNetworkTest, LossParameterGradientMatchesFiniteDifferences) {
  for (nn::Activation hidden : {nn::Activation::kTanh, nn::Activation::kRelu}) {
    SCOPED_TRACE(nn::to_string(hidden));
    MorseConfig config = small_config();
    config.hidden_activation = hidden;
    Rng rng(7);
    MorseNetwork morse(config, rng);
    const Matrix pos = random_rows(6, 5, rng, 0.5), neg = random_rows(18, 5, rng, 0.5);
    morse.net().zero_grad();
    const double l = morse.loss(pos, neg, true);
    Reference ref(morse);
    const MatrixD posd = pos.cast<double>(), negd = neg.cast<double>();
    EXPECT_NEAR(l, ref.loss(posd, negd), 1e-5 * std::max(1.0, std::abs(l)));
    const double h = 1e-6;
    auto params = morse.net().parameters();
    for (size_t p = 0; p < params.size(); ++p) {
      MatrixD numeric(params[p]->grad().rows(), params[p]->grad().cols());
      for (int i = 0; i < numeric.size(); ++i) {
        const double saved = ref.params[p].data()[i];
        ref.params[p].data()[i] = saved + h;
        const double up = ref.loss(posd, negd);
        ref.params[p].data()[i] = saved - h;
        const double down = ref.loss(posd, negd);
        ref.params[p].data()[i] = saved;
        numeric.data()[i] = (up - down) / (2 * h);
      }
      EXPECT_LT(relative_error(params[p]->grad().cast<double>(), numeric), 1e-3) << params[p]->name();
    }
  }
}

TEST(MorseNetworkTest, ActionGradientMatchesFiniteDifferences) {
  for (nn::Activation hidden : {nn::Activation::kTanh, nn::Activation::kRelu}) {
    SCOPED_TRACE(nn::to_string(hidden));
    MorseConfig config = small_config();
    config.hidden_activation = hidden;
    Rng rng(11);
    MorseNetwork morse(config, rng);
    // Half the rows near f's fixed region would have K ~ 1: a small scale keeps K in its sensitive range.
    const Matrix x = random_rows(9, 5, rng, 0.3);
    const Matrix analytic = morse.action_gradient(x);
    ASSERT_EQ(analytic.rows(), 9);
    ASSERT_EQ(analytic.cols(), 2);
    Reference ref(morse);
    const double h = 1e-6;
    MatrixD numeric(9, 2);
    MatrixD xd = x.cast<double>();
    for (int r = 0; r < 9; ++r) {
      for (int k = 0; k < 2; ++k) {
        const double saved = xd(r, 3 + k);
        xd(r, 3 + k) = saved + h;
        const double up = 1.0 - ref.kernel(xd)(r);
        xd(r, 3 + k) = saved - h;
        const double down = 1.0 - ref.kernel(xd)(r);
        xd(r, 3 + k) = saved;
        numeric(r, k) = (up - down) / (2 * h);
      }
    }
    EXPECT_LT(relative_error(analytic.cast<double>(), numeric), 1e-3);
    // The score agrees with the reference too.
    const Eigen::VectorXf m = morse.uncertainty(x);
    const Eigen::VectorXd m_ref = 1.0 - ref.kernel(x.cast<double>()).array();
    EXPECT_LT((m.cast<double>() - m_ref).cwiseAbs().maxCoeff(), 1e-5);
  }
}

// A labelled cluster: states around s0, actions around a0 (what a few labelled segments of one behaviour give).
Matrix cluster(int n, Rng& rng) {
  const float s0[4] = {0.3f, -0.2f, 0.5f, 0.1f};
  const float a0[3] = {0.6f, -0.5f, 0.4f};
  Matrix rows(n, 7);  // 4 obs + 3 action columns
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < 4; ++k) rows(i, k) = s0[k] + static_cast<float>(rng.normal(0.0, 0.05));
    for (int k = 0; k < 3; ++k) rows(i, 4 + k) = a0[k] + static_cast<float>(rng.normal(0.0, 0.03));
  }
  return rows;
}

MorseConfig cluster_config() {
  MorseConfig c;  // the shipped 3x256 ReLU network, lambda 5, M 10, lr 3e-4; a smaller batch keeps it quick
  c.batch_size = 64;
  c.obs_dim = 4;
  c.action_dim = 3;
  c.precision = nn::Precision::kFp32;
  return c;
}

TEST(MorseNetworkTest, LowOnLabelledDataHighFarFromIt) {
  Rng data_rng(1);
  const Matrix data = cluster(500, data_rng);
  Rng rng(2);
  MorseNetwork morse(cluster_config(), rng);
  EXPECT_FALSE(morse.trained());
  EXPECT_GT(morse.uncertainty(data).mean(), 0.5f);  // untrained, the data is not covered: training does the work
  const MorseTrainStats stats = morse.train(data, 100, rng);
  EXPECT_TRUE(morse.trained());
  EXPECT_EQ(stats.iterations, 100);
  EXPECT_LT(stats.positive_uncertainty, 0.2);
  EXPECT_GT(stats.negative_uncertainty, 0.8);
  EXPECT_LT(stats.last_loss, stats.first_loss);

  const Eigen::VectorXf on_data = morse.uncertainty(data);
  EXPECT_LT(on_data.mean(), 0.2f);
  EXPECT_LT(on_data.maxCoeff(), 0.5f);
  // Held-out draws of the same cluster are covered too (not a memorised set of points).
  Rng fresh(3);
  EXPECT_LT(morse.uncertainty(cluster(200, fresh)).mean(), 0.2f);
  // The same states with actions far from a0 (the opposite corner of the box): uncovered.
  Matrix far = data.topRows(200);
  for (int i = 0; i < far.rows(); ++i) {
    for (int k = 0; k < 3; ++k) far(i, 4 + k) = -far(i, 4 + k);
  }
  EXPECT_GT(morse.uncertainty(far).mean(), 0.8f);
  // Uniform actions everywhere in the box at those states: mostly uncovered.
  Matrix spread = data.topRows(200);
  for (int i = 0; i < spread.rows(); ++i) {
    for (int k = 0; k < 3; ++k) spread(i, 4 + k) = static_cast<float>(fresh.uniform(-1.0, 1.0));
  }
  EXPECT_GT(morse.uncertainty(spread).mean(), 0.8f);
}

TEST(MorseNetworkTest, SameSeedSameNetwork) {
  Rng data_rng(1);
  const Matrix data = cluster(100, data_rng);
  MorseConfig config = cluster_config();
  config.hidden = {32, 32};
  Rng a_rng(5), b_rng(5), c_rng(6);
  MorseNetwork a(config, a_rng), b(config, b_rng), c(config, c_rng);
  a.train(data, 20, a_rng);
  b.train(data, 20, b_rng);
  c.train(data, 20, c_rng);
  const Matrix probe = data.topRows(10);
  const Eigen::VectorXf ma = a.uncertainty(probe), mb = b.uncertainty(probe), mc = c.uncertainty(probe);
  EXPECT_EQ(ma, mb);
  EXPECT_NE(ma, mc);
}

TEST(MorseNetworkTest, CheckpointRoundTripContinuesIdentically) {
  Rng data_rng(1);
  const Matrix data = cluster(100, data_rng);
  MorseConfig config = cluster_config();
  config.hidden = {32, 32};
  Rng rng(5);
  MorseNetwork a(config, rng);
  a.train(data, 15, rng);
  const std::string path = ::testing::TempDir() + "/morse_roundtrip.ckpt";
  a.save(path);
  Rng other(99);
  MorseNetwork b(config, other);
  b.load(path);
  EXPECT_EQ(b.iterations_trained(), 15);
  const Matrix probe = data.topRows(10);
  EXPECT_EQ(a.uncertainty(probe), b.uncertainty(probe));
  // The Adam moments came along: the next steps are bit-identical.
  Rng ra(8), rb(8);
  a.train(data, 5, ra);
  b.train(data, 5, rb);
  EXPECT_EQ(a.uncertainty(probe), b.uncertainty(probe));
  // Nested in another checkpoint's payload.
  nn::BinaryWriter out;
  a.write(out);
  nn::BinaryReader in(out.payload(), "test payload");
  MorseNetwork c(config, other);
  c.read(in);
  EXPECT_TRUE(in.at_end());
  EXPECT_EQ(a.uncertainty(probe), c.uncertainty(probe));
  // A network of another shape refuses the file and stays as it was.
  MorseConfig wider = config;
  wider.obs_dim = 5;
  MorseNetwork d(wider, other);
  Matrix probe5(1, 8);
  probe5.setConstant(0.1f);
  const Eigen::VectorXf before = d.uncertainty(probe5);
  EXPECT_THROW(d.load(path), std::exception);
  EXPECT_EQ(before, d.uncertainty(probe5));
  std::remove(path.c_str());
}

TEST(MorseNetworkTest, LabelledStepsTakesBothSegments) {
  SegmentPairs pairs(2, 3, 7);
  pairs.first.setConstant(1.0f);
  pairs.second.setConstant(2.0f);
  const Matrix rows = MorseNetwork::labelled_steps(pairs);
  ASSERT_EQ(rows.rows(), 12);
  EXPECT_EQ(rows.topRows(6).sum(), 42.0f);
  EXPECT_EQ(rows.bottomRows(6).sum(), 84.0f);
  // From the labelled store: pair 0's first then second segment, then pair 1's.
  PairStore store(3, 7, 10, true);
  pairs.first.row(3).setConstant(5.0f);  // pair 1, step 0 of its first segment
  store.add(pairs, {0, 1});
  const Matrix stored = MorseNetwork::labelled_steps(store);
  ASSERT_EQ(stored.rows(), 12);
  EXPECT_EQ(stored.row(0), pairs.first.row(0));
  EXPECT_EQ(stored.row(3), pairs.second.row(0));
  EXPECT_EQ(stored.row(6), pairs.first.row(3));
  EXPECT_EQ(stored(6, 0), 5.0f);
}

TEST(MorseNetworkTest, BadInputIsAClearError) {
  MorseConfig config = small_config();
  Rng rng(1);
  MorseNetwork morse(config, rng);
  EXPECT_THROW(morse.uncertainty(Matrix(3, 4)), std::invalid_argument);  // wrong width
  Matrix nan_rows = Matrix::Zero(2, 5);
  nan_rows(1, 2) = std::nanf("");
  EXPECT_THROW(morse.action_gradient(nan_rows), std::invalid_argument);
  EXPECT_THROW(morse.train(Matrix(0, 5), 1, rng), std::invalid_argument);
  MorseConfig bad = config;
  bad.lambda = 0;
  EXPECT_THROW(MorseNetwork(bad, rng), std::invalid_argument);
  bad = config;
  bad.uniform_actions = 0;
  EXPECT_THROW(MorseNetwork(bad, rng), std::invalid_argument);
  bad = config;
  bad.action_low = 1.0f;
  EXPECT_THROW(MorseNetwork(bad, rng), std::invalid_argument);
}

}  // namespace
}  // namespace surf::reward
