#include "surf/reward/morse_network.h"

#include <cmath>

#include "surf/common/check.h"
#include "surf/nn/serialize.h"

namespace surf::reward {

namespace {

constexpr uint32_t kMorseFileVersion = 1;

}  // namespace

nn::MlpSpec MorseConfig::spec() const {
  nn::MlpSpec s;
  s.input_dim = input_dim();
  s.hidden = hidden;
  s.output_dim = action_dim;
  s.hidden_activation = hidden_activation;
  s.output_activation = nn::Activation::kIdentity;  // f must be able to reach any action (and beyond)
  s.init = nn::Init::kOrthogonal;
  return s;
}

void MorseConfig::validate() const {
  require(obs_dim > 0, str("morse: obs_dim must be > 0, got ", obs_dim));
  require(action_dim > 0, str("morse: action_dim must be > 0, got ", action_dim));
  require(std::isfinite(lambda) && lambda > 0, str("morse: lambda must be > 0, got ", lambda));
  require(uniform_actions > 0, str("morse: uniform_actions must be > 0, got ", uniform_actions));
  require(batch_size > 0, str("morse: batch_size must be > 0, got ", batch_size));
  require(std::isfinite(lr) && lr > 0, str("morse: lr must be > 0, got ", lr));
  require(std::isfinite(action_low) && std::isfinite(action_high) && action_low < action_high,
          str("morse: need action_low < action_high, got ", action_low, " / ", action_high));
  spec().validate();
}

double morse_loss(const Matrix& output, const Matrix& actions, int positives, float lambda, Matrix& grad_output) {
  const int64_t rows = output.rows();
  require(actions.rows() == rows && actions.cols() == output.cols(),
          str("morse_loss: actions are ", actions.rows(), "x", actions.cols(), ", output ", rows, "x",
              output.cols()));
  require(positives > 0 && positives < rows,
          str("morse_loss: need 0 < positives < rows, got ", positives, " of ", rows));
  const int64_t negatives = rows - positives;
  grad_output.resize(rows, output.cols());
  double loss = 0;
  for (int64_t r = 0; r < rows; ++r) {
    const auto d = (output.row(r) - actions.row(r)).eval();  // f(s, a) - a
    const double sq = d.squaredNorm();
    if (r < positives) {
      // -log K = (lambda/2)|d|^2: pulls f(s, a) onto a where there is data.
      loss += 0.5 * lambda * sq / positives;
      grad_output.row(r) = (static_cast<float>(lambda / positives)) * d;
    } else {
      // K pushes f(s, a_u) away from a_u elsewhere; dK/dd = -lambda K d.
      const double k = std::exp(-0.5 * lambda * sq);
      loss += k / negatives;
      grad_output.row(r) = static_cast<float>(-lambda * k / negatives) * d;
    }
  }
  return loss;
}

MorseNetwork::MorseNetwork(const MorseConfig& config, Rng& rng)
    : config_((config.validate(), config)), net_(config.spec(), rng, config.precision) {
  nn::AdamConfig adam;
  adam.lr = config_.lr;
  optimizer_ = std::make_unique<nn::Adam>(net_.parameters(), adam);
}

MorseNetwork::MorseNetwork(const MorseNetwork& other)
    : config_(other.config_), net_(other.net_) {
  optimizer_ = std::make_unique<nn::Adam>(net_.parameters(), other.optimizer_->config());
  adopt(other);  // the Adam state is copied through its own serialisation (one code path)
}

void MorseNetwork::check_features(const Matrix& features, const char* what) const {
  require(features.rows() > 0, str("MorseNetwork ", what, ": no rows"));
  require(features.cols() == config_.input_dim(),
          str("MorseNetwork ", what, ": rows have ", features.cols(), " values, expected obs ", config_.obs_dim,
              " + action ", config_.action_dim));
  require(features.allFinite(), str("MorseNetwork ", what, ": features contain NaN or infinite values"));
}

Matrix MorseNetwork::labelled_steps(const SegmentPairs& pairs) {
  require(pairs.size() > 0, "MorseNetwork labelled_steps: no pairs");
  Matrix rows(pairs.first.rows() + pairs.second.rows(), pairs.feature_dim);
  rows << pairs.first, pairs.second;
  return rows;
}

Matrix MorseNetwork::labelled_steps(const PairStore& labelled) {
  require(labelled.size() > 0, "MorseNetwork labelled_steps: the pair store is empty");
  const int64_t rows_per_segment = labelled.length();
  Matrix rows(2 * labelled.size() * rows_per_segment, labelled.feature_dim());
  int64_t row = 0;
  for (int64_t i = 0; i < labelled.size(); ++i) {
    for (int which = 0; which < 2; ++which, row += rows_per_segment) {
      rows.middleRows(row, rows_per_segment) =
          Eigen::Map<const Matrix>(labelled.segment(i, which), rows_per_segment, labelled.feature_dim());
    }
  }
  return rows;
}

void MorseNetwork::draw_minibatch(const Matrix& features, Rng& rng) {
  const int b = config_.batch_size, m = config_.uniform_actions, obs = config_.obs_dim, act = config_.action_dim;
  const int64_t n = features.rows();
  batch_rows_.resize(b + static_cast<int64_t>(b) * m, obs + act);
  for (int i = 0; i < b; ++i) {
    const int64_t pick = rng.integer(0, n - 1);
    batch_rows_.row(i) = features.row(pick);
    for (int j = 0; j < m; ++j) {
      auto row = batch_rows_.row(b + static_cast<int64_t>(i) * m + j);
      row.head(obs) = features.row(pick).head(obs);
      for (int k = 0; k < act; ++k) {
        row(obs + k) = static_cast<float>(rng.uniform(config_.action_low, config_.action_high));
      }
    }
  }
  batch_actions_ = batch_rows_.rightCols(act);
}

MorseTrainStats MorseNetwork::train(const Matrix& features, int iterations, Rng& rng) {
  check_features(features, "train");
  require(iterations >= 0, str("MorseNetwork train: iterations must be >= 0, got ", iterations));
  MorseTrainStats stats;
  const int b = config_.batch_size;
  for (int it = 0; it < iterations; ++it) {
    draw_minibatch(features, rng);
    // One pass over [positives; negatives]: the two terms differ only in their output gradient.
    const Matrix& output = net_.forward(batch_rows_);
    const double l = morse_loss(output, batch_actions_, b, config_.lambda, grad_output_);
    if (!std::isfinite(l)) throw std::runtime_error(str("MorseNetwork train: loss became ", l, " at iteration ", it));
    optimizer_->zero_grad();
    net_.backward(grad_output_, nn::GradMode::kParamsOnly);
    optimizer_->step();
    ++iterations_;
    if (it == 0) stats.first_loss = l;
    stats.last_loss = l;
    if (it + 1 == iterations) {
      const auto sq = (output - batch_actions_).rowwise().squaredNorm().array().cast<double>().eval();
      const auto unc = (1.0 - (-0.5 * config_.lambda * sq).exp()).eval();
      stats.positive_uncertainty = unc.head(b).mean();
      stats.negative_uncertainty = unc.tail(unc.size() - b).mean();
    }
  }
  stats.iterations = iterations;
  return stats;
}

Eigen::VectorXf MorseNetwork::uncertainty(const Matrix& features) {
  check_features(features, "uncertainty");
  const Matrix output = net_.predict(features);
  const auto sq = (output - features.rightCols(config_.action_dim)).rowwise().squaredNorm().array();
  return (1.0f - (-0.5f * config_.lambda * sq).exp()).matrix();
}

Matrix MorseNetwork::action_gradient(const Matrix& features) {
  check_features(features, "action_gradient");
  const int act = config_.action_dim;
  const float lambda = config_.lambda;
  // M = 1 - K, K = exp(-(lambda/2)|d|^2), d = f(s, a) - a:  dM/da = lambda K (J_a^T d - d), J_a = df/da.
  // The net's input gradient for the output weights w = lambda K d is J^T w; its action columns give the
  // first term.
  const Matrix output = net_.forward(features);
  const Matrix d = output - features.rightCols(act);
  const Eigen::ArrayXf k = (-0.5f * lambda * d.rowwise().squaredNorm().array()).exp();
  const Matrix w = (d.array().colwise() * (lambda * k)).matrix();
  const Matrix& input_grad = net_.backward(w, nn::GradMode::kInputOnly);
  return input_grad.rightCols(act) - w;
}

double MorseNetwork::loss(const Matrix& positive_rows, const Matrix& negative_rows, bool accumulate_grad) {
  check_features(positive_rows, "loss (labelled rows)");
  check_features(negative_rows, "loss (uniform-action rows)");
  Matrix rows(positive_rows.rows() + negative_rows.rows(), config_.input_dim());
  rows << positive_rows, negative_rows;
  const Matrix actions = rows.rightCols(config_.action_dim);
  Matrix grad;
  if (!accumulate_grad) {
    return morse_loss(net_.predict(rows), actions, static_cast<int>(positive_rows.rows()), config_.lambda, grad);
  }
  const Matrix& output = net_.forward(rows);
  const double l = morse_loss(output, actions, static_cast<int>(positive_rows.rows()), config_.lambda, grad);
  net_.backward(grad, nn::GradMode::kParamsOnly);
  return l;
}

void MorseNetwork::write(nn::BinaryWriter& out) const {
  out.i64("obs_dim", config_.obs_dim);
  out.i64("action_dim", config_.action_dim);
  out.f32("lambda", config_.lambda);
  out.i64("iterations", iterations_);
  net_.write(out);
  optimizer_->write(out);
}

void MorseNetwork::read(nn::BinaryReader& in) {
  const int64_t obs = in.i64("obs_dim"), act = in.i64("action_dim");
  const float lambda = in.f32("lambda");
  require(obs == config_.obs_dim && act == config_.action_dim && lambda == config_.lambda,
          str("morse network checkpoint is over obs/action ", obs, "/", act, " with lambda ", lambda,
              "; this network: ", config_.obs_dim, "/", config_.action_dim, " with lambda ", config_.lambda));
  const int64_t iterations = in.i64("iterations");
  if (iterations < 0) throw std::runtime_error("morse network checkpoint: negative iteration count");
  // Into a copy first, so a bad file leaves this network as it was.
  MorseNetwork staged(*this);
  staged.net_.read(in);
  staged.optimizer_->read(in);
  staged.iterations_ = iterations;
  adopt(staged);
}

void MorseNetwork::adopt(const MorseNetwork& other) {
  net_.copy_from(other.net_);
  nn::BinaryWriter moments;
  other.optimizer_->write(moments);
  nn::BinaryReader in(moments.payload(), "morse network Adam state");
  optimizer_->read(in);
  iterations_ = other.iterations_;
}

void MorseNetwork::save(const std::string& path) const {
  nn::BinaryWriter out;
  write(out);
  out.save(path, "morse_network", kMorseFileVersion);
}

void MorseNetwork::load(const std::string& path) {
  nn::BinaryReader in(path, "morse_network", kMorseFileVersion);
  MorseNetwork staged(*this);
  staged.read(in);
  in.expect_end();
  adopt(staged);
}

}  // namespace surf::reward
