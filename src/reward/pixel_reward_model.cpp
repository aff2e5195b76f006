#include "surf/reward/pixel_reward_model.h"

#include <algorithm>
#include <cmath>

#include "surf/common/check.h"
#include "surf/common/rng.h"
#include "surf/nn/adam.h"
#include "surf/nn/mlp.h"
#include "surf/nn/serialize.h"
#include "surf/reward/preference_loss.h"

namespace surf::reward {

using nn::Matrix;

namespace {

constexpr uint32_t kPixelRewardVersion = 1;

struct Member {
  nn::DrqEncoder encoder;
  nn::Mlp head;
  Matrix input;  // [rows, features + action_dim]
};

nn::MlpSpec head_spec(const PixelRewardConfig& c) {
  nn::MlpSpec s;
  s.input_dim = static_cast<int>(c.encoder.output_dim()) + c.action_dim;
  s.hidden = c.hidden;
  s.output_dim = 1;
  s.hidden_activation = nn::Activation::kRelu;
  s.output_activation = nn::Activation::kTanh;  // r̂ in (-1, 1)
  s.init = nn::Init::kOrthogonal;               // S: Linears orthogonal, gain 1
  return s;
}

}  // namespace

void PixelRewardConfig::validate() const {
  encoder.validate();
  require(action_dim >= 1, str("PixelRewardConfig: action_dim must be >= 1, got ", action_dim));
  require(members >= 1, str("PixelRewardConfig: members must be >= 1, got ", members));
  require(!hidden.empty(), "PixelRewardConfig: hidden needs at least one layer");
  for (int h : hidden) require(h >= 1, str("PixelRewardConfig: hidden widths must be >= 1, got ", h));
  require(lr > 0.0f, str("PixelRewardConfig: lr must be > 0, got ", lr));
  require(pass_pairs >= 1, str("PixelRewardConfig: pass_pairs must be >= 1, got ", pass_pairs));
  require(precision != nn::Precision::kAuto, "PixelRewardConfig: precision must be fp32 or bf16, not auto");
}

struct PixelRewardModel::Impl {
  PixelRewardConfig config;
  std::vector<std::unique_ptr<Member>> members;
  std::unique_ptr<nn::Adam> adam;
  std::vector<std::uint8_t> both;  // first then second segments' stacks of one loss
  Matrix both_actions, grad;

  // Member m's r̂ for n rows; caches what backward() needs.
  const Matrix& forward(int m, const std::uint8_t* stacks, const Matrix& actions) {
    Member& mb = *members[m];
    const int64_t n = actions.rows();
    const Matrix& features = mb.encoder.forward(stacks, n);
    mb.input.resize(n, features.cols() + actions.cols());
    mb.input.leftCols(features.cols()) = features;
    mb.input.rightCols(actions.cols()) = actions;
    return mb.head.forward(mb.input);
  }
};

PixelRewardModel::PixelRewardModel(const PixelRewardConfig& config, uint64_t seed)
    : impl_(std::make_unique<Impl>()) {
  config.validate();
  impl_->config = config;
  Rng rng(seed);
  std::vector<nn::Parameter*> all;
  for (int m = 0; m < config.members; ++m) {
    // The encoder first, then the head, from one stream: members differ by where they start in it.
    nn::DrqEncoder encoder(config.encoder, rng, config.precision);
    nn::Mlp head(head_spec(config), rng, config.precision);
    impl_->members.push_back(std::make_unique<Member>(Member{std::move(encoder), std::move(head), Matrix()}));
  }
  for (int m = 0; m < config.members; ++m)
    for (nn::Parameter* p : parameters(m)) all.push_back(p);
  nn::AdamConfig adam;
  adam.lr = config.lr;
  impl_->adam = std::make_unique<nn::Adam>(all, adam);
}

PixelRewardModel::~PixelRewardModel() = default;
PixelRewardModel::PixelRewardModel(PixelRewardModel&&) noexcept = default;
PixelRewardModel& PixelRewardModel::operator=(PixelRewardModel&&) noexcept = default;

const PixelRewardConfig& PixelRewardModel::config() const { return impl_->config; }

std::vector<nn::Parameter*> PixelRewardModel::parameters(int m) {
  require(m >= 0 && m < impl_->config.members, str("PixelRewardModel: no member ", m));
  std::vector<nn::Parameter*> out = impl_->members[m]->encoder.parameters();
  for (nn::Parameter* p : impl_->members[m]->head.parameters()) out.push_back(p);
  return out;
}

int64_t PixelRewardModel::adam_steps() const { return impl_->adam->steps(); }

void PixelRewardModel::member_predict(int m, const std::uint8_t* stacks, const Matrix& actions, Matrix& reward) {
  require(m >= 0 && m < impl_->config.members, str("PixelRewardModel: no member ", m));
  require(actions.cols() == impl_->config.action_dim,
          str("PixelRewardModel: actions have ", actions.cols(), " columns, the model ", impl_->config.action_dim));
  reward = impl_->forward(m, stacks, actions);
}

void PixelRewardModel::predict(const std::uint8_t* stacks, const Matrix& actions, Matrix& reward, int chunk) {
  require(chunk >= 1, "PixelRewardModel predict: chunk must be >= 1");
  const int64_t n = actions.rows(), bytes = impl_->config.encoder.input_size();
  reward = Matrix::Zero(n, 1);
  Matrix part, out;
  for (int64_t begin = 0; begin < n; begin += chunk) {
    const int64_t rows = std::min<int64_t>(chunk, n - begin);
    part = actions.middleRows(begin, rows);
    for (int m = 0; m < impl_->config.members; ++m) {
      member_predict(m, stacks + begin * bytes, part, out);
      reward.middleRows(begin, rows) += out / static_cast<float>(impl_->config.members);
    }
  }
}

PixelRewardStats PixelRewardModel::member_loss(int m, const PixelSegmentPairs& pairs) {
  require(static_cast<int>(pairs.labels.size()) == pairs.pairs, "PixelRewardModel: one label per pair needed");
  PixelRewardStats stats;
  int correct = 0;
  member_passes(m, pairs, [&](int begin, int count, const PassReturns& first, const PassReturns& second,
                              PassGrads& grad_first, PassGrads& grad_second) {
    const std::vector<int> labels(pairs.labels.begin() + begin, pairs.labels.begin() + begin + count);
    const PreferenceLoss loss = preference_loss(first.cast<double>().rowwise().sum(),
                                                second.cast<double>().rowwise().sum(), labels);
    const double share = static_cast<double>(count) / pairs.pairs;  // the pass's part of the batch mean
    for (int p = 0; p < count; ++p) {  // d(sum)/d(r̂_i) = 1 for every step of the segment
      grad_first.row(p).setConstant(static_cast<float>(share * loss.grad_first(p)));
      grad_second.row(p).setConstant(static_cast<float>(share * loss.grad_second(p)));
    }
    stats.loss += share * loss.loss;
    correct += loss.correct;
  });
  stats.accuracy = static_cast<double>(correct) / pairs.pairs;
  return stats;
}

void PixelRewardModel::member_passes(int m, const PixelSegmentPairs& pairs, const PassLoss& loss) {
  Impl& im = *impl_;
  require(m >= 0 && m < im.config.members, str("PixelRewardModel: no member ", m));
  const int64_t rows = static_cast<int64_t>(pairs.pairs) * pairs.length, bytes = im.config.encoder.input_size();
  require(pairs.pairs >= 1 && pairs.length >= 1 && static_cast<int64_t>(pairs.first_stacks.size()) == rows * bytes &&
              static_cast<int64_t>(pairs.second_stacks.size()) == rows * bytes &&
              pairs.first_actions.rows() == rows && pairs.second_actions.rows() == rows &&
              pairs.first_actions.cols() == im.config.action_dim &&
              pairs.second_actions.cols() == im.config.action_dim,
          "PixelRewardModel: segment pairs of inconsistent sizes");
  const int64_t length = pairs.length;
  for (int begin = 0; begin < pairs.pairs; begin += im.config.pass_pairs) {
    const int count = std::min(im.config.pass_pairs, pairs.pairs - begin);
    const int64_t first_row = begin * length, n = count * length;
    // One forward over both segments of the pass's pairs, so one backward serves its part of the loss.
    const auto stacks = [&](const std::vector<std::uint8_t>& v) { return v.begin() + first_row * bytes; };
    im.both.assign(stacks(pairs.first_stacks), stacks(pairs.first_stacks) + n * bytes);
    im.both.insert(im.both.end(), stacks(pairs.second_stacks), stacks(pairs.second_stacks) + n * bytes);
    im.both_actions.resize(2 * n, im.config.action_dim);
    im.both_actions.topRows(n) = pairs.first_actions.middleRows(first_row, n);
    im.both_actions.bottomRows(n) = pairs.second_actions.middleRows(first_row, n);
    const Matrix& r = im.forward(m, im.both.data(), im.both_actions);
    im.grad = Matrix::Zero(2 * n, 1);
    const PassReturns first(r.data(), count, length), second(r.data() + n, count, length);
    PassGrads grad_first(im.grad.data(), count, length), grad_second(im.grad.data() + n, count, length);
    loss(begin, count, first, second, grad_first, grad_second);
    member_backward(m, im.grad);
  }
}

void PixelRewardModel::release_workspaces() {
  for (auto& mb : impl_->members) {
    mb->encoder.release_workspaces();
    mb->head.release_workspaces();
    mb->input = Matrix();
  }
  impl_->both = {};
  impl_->both_actions = Matrix();
  impl_->grad = Matrix();
}

PixelRewardStats PixelRewardModel::train_step(const PixelSegmentPairs& pairs) {
  PixelRewardStats total;
  const int members = impl_->config.members;
  for (int m = 0; m < members; ++m) {
    impl_->adam->zero_grad();  // every member's: the others step on their momentum alone (S's side effect)
    const PixelRewardStats s = member_loss(m, pairs);
    impl_->adam->step();
    total.loss += s.loss / members;
    total.accuracy += s.accuracy / members;
  }
  return total;
}

const Matrix& PixelRewardModel::member_forward(int m, const std::uint8_t* stacks, const Matrix& actions) {
  require(m >= 0 && m < impl_->config.members, str("PixelRewardModel: no member ", m));
  require(actions.cols() == impl_->config.action_dim,
          str("PixelRewardModel: actions have ", actions.cols(), " columns, the model ", impl_->config.action_dim));
  return impl_->forward(m, stacks, actions);
}

void PixelRewardModel::member_backward(int m, const Matrix& grad) {
  require(m >= 0 && m < impl_->config.members, str("PixelRewardModel: no member ", m));
  Member& mb = *impl_->members[m];
  require(grad.cols() == 1 && grad.rows() == mb.input.rows(),
          str("PixelRewardModel: a gradient of ", grad.rows(), " rows for a forward of ", mb.input.rows()));
  const Matrix& grad_input = mb.head.backward(grad, nn::GradMode::kAll);
  mb.encoder.backward(grad_input.leftCols(grad_input.cols() - impl_->config.action_dim));
}

void PixelRewardModel::zero_grad() { impl_->adam->zero_grad(); }

void PixelRewardModel::adam_step() { impl_->adam->step(); }

void PixelRewardModel::save(const std::string& path) const {
  nn::BinaryWriter out;
  out.u32("members", static_cast<uint32_t>(impl_->config.members));
  for (const auto& mb : impl_->members) {
    mb->encoder.write(out);
    mb->head.write(out);
  }
  impl_->adam->write(out);
  out.save(path, "pixel_reward", kPixelRewardVersion);
}

void PixelRewardModel::load(const std::string& path) {
  // Into a copy first, so that a failed load leaves this model unchanged.
  PixelRewardModel loaded(impl_->config, 0);
  nn::BinaryReader in(path, "pixel_reward", kPixelRewardVersion);
  const uint32_t members = in.u32("members");
  if (members != static_cast<uint32_t>(impl_->config.members))
    throw std::runtime_error(str("pixel reward checkpoint '", path, "' has ", members, " members, this model ",
                                 impl_->config.members));
  for (auto& mb : loaded.impl_->members) {
    mb->encoder.read(in);
    mb->head.read(in);
  }
  loaded.impl_->adam->read(in);
  in.expect_end();
  *this = std::move(loaded);
}

}  // namespace surf::reward
