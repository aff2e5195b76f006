// GCC 12 reports a false -Wmaybe-uninitialized inside Eigen's min/max/tanh kernels.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

#include "surf/rl/drqv2_losses.h"

#include <algorithm>

#include "surf/common/check.h"
#include "surf/nn/loss.h"
#include "surf/nn/serialize.h"

namespace surf::rl {

namespace {

nn::MlpSpec head_spec(int input, int hidden, int output, nn::Activation act, nn::Activation out_act) {
  nn::MlpSpec s;
  s.input_dim = input;
  s.hidden = {hidden, hidden};
  s.output_dim = output;
  s.hidden_activation = act;
  s.output_activation = out_act;
  s.init = nn::Init::kOrthogonal;  // DrQ-v2's weight_init: orthogonal gain 1, zero bias
  return s;
}

nn::MlpSpec policy_spec(const DrqNetShape& s) {
  return head_spec(s.feature_dim, s.hidden, s.action_dim, s.hidden_activation, nn::Activation::kTanh);
}

nn::MlpSpec q_spec(const DrqNetShape& s) {
  return head_spec(s.feature_dim + s.action_dim, s.hidden, 1, s.hidden_activation, nn::Activation::kIdentity);
}

void check_rows(const Matrix& m, int64_t rows, int64_t cols, const char* what) {
  if (m.rows() != rows || m.cols() != cols)
    throw std::invalid_argument(str(what, " is ", m.rows(), "x", m.cols(), ", expected ", rows, "x", cols));
}

}  // namespace

void DrqNetShape::validate() const {
  require(input_dim >= 1, str("DrqNetShape: input_dim must be >= 1, got ", input_dim));
  require(feature_dim >= 1, str("DrqNetShape: feature_dim must be >= 1, got ", feature_dim));
  require(hidden >= 1, str("DrqNetShape: hidden must be >= 1, got ", hidden));
  require(action_dim >= 1, str("DrqNetShape: action_dim must be >= 1, got ", action_dim));
}

bool DrqNetShape::operator==(const DrqNetShape& o) const {
  return input_dim == o.input_dim && feature_dim == o.feature_dim && hidden == o.hidden &&
         action_dim == o.action_dim && hidden_activation == o.hidden_activation;
}

int64_t DrqNetShape::actor_macs_per_sample() const {
  return static_cast<int64_t>(input_dim) * feature_dim + policy_spec(*this).macs_per_sample();
}

int64_t DrqNetShape::critic_macs_per_sample() const {
  return static_cast<int64_t>(input_dim) * feature_dim + 2 * q_spec(*this).macs_per_sample();
}

// ---- actor

DrqActor::DrqActor(const DrqNetShape& shape, Rng& rng, nn::Precision precision)
    : shape_((shape.validate(), shape)),
      trunk_(shape.input_dim, shape.feature_dim, rng, precision),
      policy_(policy_spec(shape), rng, precision) {}

const Matrix& DrqActor::forward(const Matrix& features) {
  check_rows(features, features.rows(), shape_.input_dim, "DrqActor forward: features");
  return policy_.forward(trunk_.forward(features));
}

void DrqActor::backward(const Matrix& grad_mu) {
  trunk_.backward(policy_.backward(grad_mu, nn::GradMode::kAll), /*want_input_grad=*/false);
}

void DrqActor::predict(const Matrix& features, Matrix& mu) {
  check_rows(features, features.rows(), shape_.input_dim, "DrqActor predict: features");
  trunk_.predict(features, trunk_predicted_);
  policy_.predict(trunk_predicted_, mu);
}

void DrqActor::zero_grad() {
  trunk_.zero_grad();
  policy_.zero_grad();
}

std::vector<nn::Parameter*> DrqActor::parameters() {
  std::vector<nn::Parameter*> out = trunk_.parameters();
  for (nn::Parameter* p : policy_.parameters()) out.push_back(p);
  return out;
}

std::vector<const nn::Parameter*> DrqActor::parameters() const {
  std::vector<const nn::Parameter*> out = trunk_.parameters();
  for (const nn::Parameter* p : policy_.parameters()) out.push_back(p);
  return out;
}

void DrqActor::write(nn::BinaryWriter& out) const {
  trunk_.write(out);
  policy_.write(out);
}

void DrqActor::read(nn::BinaryReader& in) {
  trunk_.read(in);
  policy_.read(in);
}

// ---- critic

DrqCritic::DrqCritic(const DrqNetShape& shape, Rng& rng, nn::Precision precision)
    : shape_((shape.validate(), shape)),
      trunk_(shape.input_dim, shape.feature_dim, rng, precision),
      head1_(q_spec(shape), rng, precision),
      head2_(q_spec(shape), rng, precision) {}

DrqCritic::DrqCritic(const DrqCritic& other)
    : shape_(other.shape_), trunk_(other.trunk_), head1_(other.head1_), head2_(other.head2_) {}

void DrqCritic::check_inputs(const Matrix& features, const Matrix& action, const char* what) const {
  check_rows(features, features.rows(), shape_.input_dim, what);
  check_rows(action, features.rows(), shape_.action_dim, what);
}

void DrqCritic::forward(const Matrix& features, const Matrix& action) {
  check_inputs(features, action, "DrqCritic forward: features / action");
  const Matrix& h = trunk_.forward(features);
  joined_.resize(h.rows(), shape_.feature_dim + shape_.action_dim);
  joined_.leftCols(shape_.feature_dim) = h;
  joined_.rightCols(shape_.action_dim) = action;
  q1_out_ = head1_.forward(joined_);
  q2_out_ = head2_.forward(joined_);
}

const Matrix& DrqCritic::backward(const Matrix& grad_q1, const Matrix& grad_q2, bool want_feature_grad) {
  require(q1_out_.rows() > 0, "DrqCritic backward: no forward pass to differentiate");
  check_rows(grad_q1, q1_out_.rows(), 1, "DrqCritic backward: grad_q1");
  check_rows(grad_q2, q2_out_.rows(), 1, "DrqCritic backward: grad_q2");
  // The trunk output feeds both heads: its gradient is the sum of their input gradients' feature columns.
  grad_joined_ = head1_.backward(grad_q1, nn::GradMode::kAll).leftCols(shape_.feature_dim);
  grad_joined_ += head2_.backward(grad_q2, nn::GradMode::kAll).leftCols(shape_.feature_dim);
  return trunk_.backward(grad_joined_, want_feature_grad);
}

const Matrix& DrqCritic::action_grad(const Matrix& grad_q1, const Matrix& grad_q2) {
  require(q1_out_.rows() > 0, "DrqCritic action_grad: no forward pass to differentiate");
  check_rows(grad_q1, q1_out_.rows(), 1, "DrqCritic action_grad: grad_q1");
  check_rows(grad_q2, q2_out_.rows(), 1, "DrqCritic action_grad: grad_q2");
  grad_action_ = head1_.backward(grad_q1, nn::GradMode::kInputOnly).rightCols(shape_.action_dim);
  grad_action_ += head2_.backward(grad_q2, nn::GradMode::kInputOnly).rightCols(shape_.action_dim);
  return grad_action_;
}

void DrqCritic::predict(const Matrix& features, const Matrix& action, Matrix& q1, Matrix& q2) {
  check_inputs(features, action, "DrqCritic predict: features / action");
  trunk_.predict(features, trunk_predicted_);
  Matrix joined(features.rows(), shape_.feature_dim + shape_.action_dim);
  joined.leftCols(shape_.feature_dim) = trunk_predicted_;
  joined.rightCols(shape_.action_dim) = action;
  head1_.predict(joined, q1);
  head2_.predict(joined, q2);
}

void DrqCritic::zero_grad() {
  trunk_.zero_grad();
  head1_.zero_grad();
  head2_.zero_grad();
}

std::vector<nn::Parameter*> DrqCritic::parameters() {
  std::vector<nn::Parameter*> out = trunk_.parameters();
  for (nn::Parameter* p : head1_.parameters()) out.push_back(p);
  for (nn::Parameter* p : head2_.parameters()) out.push_back(p);
  return out;
}

std::vector<const nn::Parameter*> DrqCritic::parameters() const {
  std::vector<const nn::Parameter*> out = trunk_.parameters();
  for (const nn::Parameter* p : head1_.parameters()) out.push_back(p);
  for (const nn::Parameter* p : head2_.parameters()) out.push_back(p);
  return out;
}

void DrqCritic::copy_from(const DrqCritic& other) {
  require(other.shape_ == shape_, "DrqCritic copy_from: shapes differ");
  trunk_.copy_from(other.trunk_);
  head1_.copy_from(other.head1_);
  head2_.copy_from(other.head2_);
}

void DrqCritic::polyak_from(const DrqCritic& other, float tau) {
  require(other.shape_ == shape_, "DrqCritic polyak_from: shapes differ");
  trunk_.polyak_from(other.trunk_, tau);
  head1_.polyak_from(other.head1_, tau);
  head2_.polyak_from(other.head2_, tau);
}

void DrqCritic::write(nn::BinaryWriter& out) const {
  trunk_.write(out);
  head1_.write(out);
  head2_.write(out);
}

void DrqCritic::read(nn::BinaryReader& in) {
  trunk_.read(in);
  head1_.read(in);
  head2_.read(in);
}

// ---- losses

void truncated_normal_sample(const Matrix& mu, float stddev, float clip, const Matrix& noise, Matrix& action) {
  check_rows(noise, mu.rows(), mu.cols(), "truncated_normal_sample: noise");
  require(stddev >= 0.0f, str("truncated_normal_sample: stddev must be >= 0, got ", stddev));
  constexpr float kBound = 1.0f - 1e-6f;
  action.resize(mu.rows(), mu.cols());
  for (int64_t i = 0; i < mu.size(); ++i) {
    float eps = stddev * noise.data()[i];
    if (clip > 0.0f) eps = std::clamp(eps, -clip, clip);
    action.data()[i] = std::clamp(mu.data()[i] + eps, -kBound, kBound);
  }
}

void drqv2_critic_target(DrqActor& actor, DrqCritic& target_critic, const Matrix& next_features,
                         const Matrix& reward, const Matrix& discount, float stddev, float clip,
                         const Matrix& noise, Matrix& target) {
  const int64_t batch = next_features.rows();
  check_rows(reward, batch, 1, "drqv2_critic_target: reward");
  check_rows(discount, batch, 1, "drqv2_critic_target: discount");
  Matrix mu, next_action, q1, q2;
  actor.predict(next_features, mu);
  truncated_normal_sample(mu, stddev, clip, noise, next_action);
  target_critic.predict(next_features, next_action, q1, q2);
  target = reward + (discount.array() * q1.cwiseMin(q2).array()).matrix();
}

DrqCriticLoss drqv2_critic_loss(DrqCritic& critic, const Matrix& features, const Matrix& action,
                                const Matrix& target, bool backward, Matrix* grad_features) {
  check_rows(target, features.rows(), 1, "drqv2_critic_loss: target");
  critic.forward(features, action);
  Matrix grad1, grad2;
  DrqCriticLoss r;
  r.loss = nn::mse_loss(critic.q1(), target, backward ? &grad1 : nullptr) +
           nn::mse_loss(critic.q2(), target, backward ? &grad2 : nullptr);
  r.mean_q1 = critic.q1().cast<double>().mean();
  r.mean_q2 = critic.q2().cast<double>().mean();
  r.mean_target = target.cast<double>().mean();
  if (backward) {
    const Matrix& g = critic.backward(grad1, grad2, grad_features != nullptr);
    if (grad_features) *grad_features = g;
  }
  return r;
}

DrqActorLoss drqv2_actor_loss(DrqActor& actor, DrqCritic& critic, const Matrix& features, float stddev,
                              float clip, const Matrix& noise, bool backward) {
  const int64_t batch = features.rows();
  Matrix action;
  truncated_normal_sample(actor.forward(features), stddev, clip, noise, action);
  critic.forward(features, action);
  const Matrix &q1 = critic.q1(), &q2 = critic.q2();
  DrqActorLoss r;
  r.mean_min_q = q1.cwiseMin(q2).cast<double>().mean();
  r.loss = -r.mean_min_q;
  if (!backward) return r;
  // d loss / d min = -1/B, routed to whichever head is the minimum (ties to Q1, as torch.min's gradient).
  const float scale = -1.0f / static_cast<float>(batch);
  Matrix grad1(batch, 1), grad2(batch, 1);
  for (int64_t b = 0; b < batch; ++b) {
    const bool first = q1(b, 0) <= q2(b, 0);
    grad1(b, 0) = first ? scale : 0.0f;
    grad2(b, 0) = first ? 0.0f : scale;
  }
  // Straight-through sample: d a / d mu = 1, so the action gradient is mu's.
  actor.backward(critic.action_grad(grad1, grad2));
  return r;
}

}  // namespace surf::rl
