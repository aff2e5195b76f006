#include "surf/nn/trunk.h"

#include "surf/common/check.h"
#include "surf/nn/serialize.h"

namespace surf::nn {

namespace {

MlpSpec linear_spec(int input_dim, int feature_dim) {
  MlpSpec s;
  s.input_dim = input_dim;
  s.output_dim = feature_dim;
  s.hidden_activation = Activation::kIdentity;
  s.output_activation = Activation::kIdentity;  // the tanh comes after the LayerNorm
  s.init = Init::kOrthogonal;
  return s;
}

}  // namespace

Trunk::Trunk(int input_dim, int feature_dim, Rng& rng, Precision precision)
    : linear_(linear_spec(input_dim, feature_dim), rng, precision), norm_(feature_dim) {}

Trunk::Trunk(const Trunk& other) : linear_(other.linear_), norm_(other.norm_.dim(), other.norm_.eps()) {
  norm_.copy_from(other.norm_);
}

const Matrix& Trunk::forward(const Matrix& features) {
  const Matrix& normed = norm_.forward(linear_.forward(features));
  output_ = normed.array().tanh().matrix();
  return output_;
}

const Matrix& Trunk::backward(const Matrix& grad_output, bool want_input_grad) {
  require(output_.rows() > 0, "Trunk backward: no forward pass to differentiate");
  require(grad_output.rows() == output_.rows() && grad_output.cols() == output_.cols(),
          str("Trunk backward: gradient is ", grad_output.rows(), "x", grad_output.cols(), ", expected ",
              output_.rows(), "x", output_.cols()));
  grad_ = (grad_output.array() * (1.0f - output_.array().square())).matrix();
  return linear_.backward(norm_.backward(grad_), want_input_grad ? GradMode::kAll : GradMode::kParamsOnly);
}

void Trunk::predict(const Matrix& features, Matrix& output) {
  Matrix linear;
  linear_.predict(features, linear);
  norm_.predict(linear, output);
  output = output.array().tanh().matrix();
}

void Trunk::zero_grad() {
  linear_.zero_grad();
  norm_.zero_grad();
}

std::vector<Parameter*> Trunk::parameters() {
  std::vector<Parameter*> out = linear_.parameters();
  for (Parameter* p : norm_.parameters()) out.push_back(p);
  return out;
}

std::vector<const Parameter*> Trunk::parameters() const {
  std::vector<const Parameter*> out = linear_.parameters();
  for (const Parameter* p : norm_.parameters()) out.push_back(p);
  return out;
}

void Trunk::copy_from(const Trunk& other) {
  linear_.copy_from(other.linear_);
  norm_.copy_from(other.norm_);
}

void Trunk::polyak_from(const Trunk& other, float tau) {
  linear_.polyak_from(other.linear_, tau);
  require(other.norm_.dim() == norm_.dim(), "Trunk polyak_from: feature dims differ");
  auto mine = norm_.parameters();
  auto theirs = other.norm_.parameters();
  for (size_t i = 0; i < mine.size(); ++i) {
    Matrix& target = mine[i]->mutable_value();
    target = tau * theirs[i]->value() + (1.0f - tau) * target;
  }
}

void Trunk::write(BinaryWriter& out) const {
  out.text("net", "trunk");
  linear_.write(out);
  norm_.write(out);
}

void Trunk::read(BinaryReader& in) {
  if (in.text("net") != "trunk") throw std::runtime_error("checkpoint: expected a trunk");
  // The MLP's read commits only after its whole payload parsed; a LayerNorm failure after it would leave the
  // linear part loaded, so read both into a copy and commit at the end.
  Trunk staged(*this);
  staged.linear_.read(in);
  staged.norm_.read(in);
  copy_from(staged);
}

}  // namespace surf::nn
