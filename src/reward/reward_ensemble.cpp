#include "surf/reward/reward_ensemble.h"

#include <algorithm>
#include <cmath>

#include "surf/common/check.h"
#include "surf/nn/loss.h"
#include "surf/nn/serialize.h"

namespace surf::reward {

namespace {
constexpr uint32_t kEnsembleVersion = 1;
}

nn::MlpSpec RewardEnsembleConfig::member_spec() const {
  nn::MlpSpec spec;
  spec.input_dim = input_dim();
  spec.hidden = hidden;
  spec.output_dim = 1;
  spec.hidden_activation = hidden_activation;
  spec.output_activation = output_activation;
  spec.init = nn::Init::kTorchDefault;
  return spec;
}

void RewardEnsembleConfig::validate() const {
  require(obs_dim > 0 && action_dim > 0,
          str("reward ensemble: obs_dim and action_dim must be > 0, got ", obs_dim, ", ", action_dim));
  require(members >= 1, str("reward ensemble: need >= 1 member, got ", members));
  require(lr > 0, str("reward ensemble: lr must be > 0, got ", lr));
  require(predict_chunk > 0, "reward ensemble: predict_chunk must be > 0");
  member_spec().validate();
}

RewardEnsemble::RewardEnsemble(const RewardEnsembleConfig& config, Rng& rng) : config_(config) {
  config_.validate();
  members_.reserve(config_.members);
  for (int i = 0; i < config_.members; ++i) members_.emplace_back(config_.member_spec(), rng, config_.precision);
  std::vector<nn::Parameter*> parameters;
  for (auto& member : members_)
    for (nn::Parameter* p : member.parameters()) parameters.push_back(p);
  nn::AdamConfig adam;
  adam.lr = config_.lr;
  optimizer_ = std::make_unique<nn::Adam>(parameters, adam);
}

nn::Mlp& RewardEnsemble::member(int i) {
  require(i >= 0 && i < size(), str("reward ensemble: member ", i, " out of range [0, ", size(), ")"));
  return members_[i];
}

template <typename Sink>
void RewardEnsemble::for_each_member_chunk(const Matrix& features, Sink&& sink) {
  require(features.cols() == config_.input_dim(),
          str("reward ensemble: features have ", features.cols(), " columns, expected obs+action = ",
              config_.input_dim()));
  nn::require_finite(features, "reward ensemble input");
  const int64_t chunk = config_.predict_chunk;
  for (int64_t start = 0; start < features.rows(); start += chunk) {
    const int64_t rows = std::min(chunk, features.rows() - start);
    // A batch that fits one chunk runs as it is; longer inputs run in chunks with the last one zero-padded, so
    // bulk relabelling compiles one shape however many rows the buffer holds.
    const Matrix* input = &features;
    if (features.rows() > chunk) {
      chunk_input_.resize(chunk, features.cols());
      chunk_input_.topRows(rows) = features.middleRows(start, rows);
      if (rows < chunk) chunk_input_.bottomRows(chunk - rows).setZero();
      input = &chunk_input_;
    }
    for (int m = 0; m < size(); ++m) {
      members_[m].predict(*input, chunk_output_);
      sink(m, start, chunk_output_, rows);
    }
  }
}

Eigen::VectorXf RewardEnsemble::predict(const Matrix& features) {
  Eigen::VectorXf out = Eigen::VectorXf::Zero(features.rows());
  for_each_member_chunk(features, [&](int, int64_t start, const Matrix& y, int64_t rows) {
    out.segment(start, rows) += y.col(0).head(rows);
  });
  out /= float(size());
  return out;
}

void RewardEnsemble::predict_mean_std(const Matrix& features, Eigen::VectorXf& mean, Eigen::VectorXf& spread) {
  const int64_t n = features.rows();
  Eigen::MatrixXf each(size(), n);
  for_each_member_chunk(features, [&](int m, int64_t start, const Matrix& y, int64_t rows) {
    each.row(m).segment(start, rows) = y.col(0).head(rows).transpose();
  });
  // The mean adds the members in predict()'s order, so r_hat is the same with or without the bonus.
  mean = Eigen::VectorXf::Zero(n);
  for (int m = 0; m < size(); ++m) mean += each.row(m).transpose();
  mean /= float(size());
  spread.resize(n);
  for (int64_t i = 0; i < n; ++i) {
    const double mu = each.col(i).cast<double>().mean();
    spread(i) = static_cast<float>(std::sqrt((each.col(i).cast<double>().array() - mu).square().mean()));
  }
}

void RewardEnsemble::predict(const float* obs, const float* actions, int64_t n, float* rewards, float* bonus) {
  require(n >= 0 && (n == 0 || (obs && actions && rewards)), "reward ensemble: null arrays");
  const int ds = config_.obs_dim, da = config_.action_dim;
  const int64_t chunk = config_.predict_chunk;
  Matrix features;
  for (int64_t start = 0; start < n; start += chunk) {
    const int64_t rows = std::min(chunk, n - start);
    features.resize(rows, ds + da);
    for (int64_t r = 0; r < rows; ++r) {
      std::copy_n(obs + (start + r) * ds, ds, features.row(r).data());
      std::copy_n(actions + (start + r) * da, da, features.row(r).data() + ds);
    }
    if (bonus) {
      Eigen::VectorXf y, spread;
      predict_mean_std(features, y, spread);
      std::copy_n(y.data(), rows, rewards + start);
      std::copy_n(spread.data(), rows, bonus + start);
      continue;
    }
    const Eigen::VectorXf y = predict(features);
    std::copy_n(y.data(), rows, rewards + start);
  }
}

Eigen::VectorXf RewardEnsemble::member_rewards(int member_index, const Matrix& features) {
  member(member_index);  // range check
  Eigen::VectorXf out(features.rows());
  for_each_member_chunk(features, [&](int m, int64_t start, const Matrix& y, int64_t rows) {
    if (m == member_index) out.segment(start, rows) = y.col(0).head(rows);
  });
  return out;
}

void RewardEnsemble::segment_returns(const SegmentPairs& pairs, MemberReturns& first, MemberReturns& second) {
  pairs.validate();
  const int n = pairs.size(), length = pairs.length;
  first = MemberReturns::Zero(size(), n);
  second = MemberReturns::Zero(size(), n);
  for (int which = 0; which < 2; ++which) {
    MemberReturns& out = which == 0 ? first : second;
    for_each_member_chunk(which == 0 ? pairs.first : pairs.second,
                          [&](int m, int64_t start, const Matrix& y, int64_t rows) {
                            for (int64_t r = 0; r < rows; ++r) out(m, (start + r) / length) += y(r, 0);
                          });
  }
}

void RewardEnsemble::save(const std::string& path) const {
  nn::BinaryWriter out;
  out.i64("obs_dim", config_.obs_dim);
  out.i64("action_dim", config_.action_dim);
  out.i64("members", size());
  for (const auto& member : members_) member.write(out);
  optimizer_->write(out);
  out.save(path, "reward_ensemble", kEnsembleVersion);
}

void RewardEnsemble::load(const std::string& path) {
  nn::BinaryReader in(path, "reward_ensemble", kEnsembleVersion);
  const int64_t obs_dim = in.i64("obs_dim"), action_dim = in.i64("action_dim"), members = in.i64("members");
  require(obs_dim == config_.obs_dim && action_dim == config_.action_dim && members == size(),
          str("reward ensemble file ", path, " has ", members, " members over obs/action ", obs_dim, "/",
              action_dim, "; this ensemble: ", size(), " over ", config_.obs_dim, "/", config_.action_dim));
  for (auto& member : members_) member.read(in);
  optimizer_->read(in);
  in.expect_end();
}

}  // namespace surf::reward
