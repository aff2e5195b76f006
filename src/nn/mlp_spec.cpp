#include <sstream>

#include "surf/common/check.h"
#include "surf/nn/mlp.h"

namespace surf::nn {

Activation parse_activation(const std::string& text) {
  if (text == "identity") return Activation::kIdentity;
  if (text == "relu") return Activation::kRelu;
  if (text == "leaky_relu") return Activation::kLeakyRelu;
  if (text == "tanh") return Activation::kTanh;
  throw std::invalid_argument(str("unknown activation '", text, "' (identity, relu, leaky_relu, tanh)"));
}

std::string to_string(Activation activation) {
  switch (activation) {
    case Activation::kIdentity:
      return "identity";
    case Activation::kRelu:
      return "relu";
    case Activation::kLeakyRelu:
      return "leaky_relu";
    case Activation::kTanh:
      return "tanh";
  }
  return "?";
}

Init parse_init(const std::string& text) {
  if (text == "orthogonal") return Init::kOrthogonal;
  if (text == "torch_default") return Init::kTorchDefault;
  throw std::invalid_argument(str("unknown init '", text, "' (orthogonal, torch_default)"));
}

std::string to_string(Init init) { return init == Init::kOrthogonal ? "orthogonal" : "torch_default"; }

void MlpSpec::validate() const {
  require(input_dim > 0, str("MlpSpec: input_dim must be > 0, got ", input_dim));
  require(output_dim > 0, str("MlpSpec: output_dim must be > 0, got ", output_dim));
  for (size_t i = 0; i < hidden.size(); ++i) {
    require(hidden[i] > 0, str("MlpSpec: hidden[", i, "] must be > 0, got ", hidden[i]));
  }
  require(output_activation == Activation::kIdentity || output_activation == Activation::kTanh,
          str("MlpSpec: output activation must be identity or tanh, got ", to_string(output_activation)));
}

int64_t MlpSpec::num_parameters() const {
  int64_t total = 0, in = input_dim;
  for (int width : hidden) {
    total += (in + 1) * width;
    in = width;
  }
  return total + (in + 1) * output_dim;
}

int64_t MlpSpec::macs_per_sample() const {
  int64_t total = 0, in = input_dim;
  for (int width : hidden) {
    total += in * width;
    in = width;
  }
  return total + in * output_dim;
}

std::string MlpSpec::describe() const {
  std::ostringstream out;
  out << input_dim;
  for (int width : hidden) out << "-" << width;
  out << "-" << output_dim << " " << to_string(hidden_activation) << "/" << to_string(output_activation)
      << " " << to_string(init);
  return out.str();
}

bool MlpSpec::operator==(const MlpSpec& other) const {
  return input_dim == other.input_dim && hidden == other.hidden && output_dim == other.output_dim &&
         hidden_activation == other.hidden_activation && output_activation == other.output_activation &&
         init == other.init;
}

}  // namespace surf::nn
