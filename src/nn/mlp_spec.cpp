#include <sstream>

#include "surf/common/check.h"
#include "surf/common/enum_names.h"
#include "surf/nn/mlp.h"

namespace surf::nn {

namespace {
constexpr EnumTable<Activation, 4> kActivations = {{{Activation::kIdentity, "identity"},
                                                    {Activation::kRelu, "relu"},
                                                    {Activation::kLeakyRelu, "leaky_relu"},
                                                    {Activation::kTanh, "tanh"}}};
constexpr EnumTable<Init, 2> kInits = {{{Init::kOrthogonal, "orthogonal"}, {Init::kTorchDefault, "torch_default"}}};
}  // namespace

Activation parse_activation(const std::string& text) { return parse_enum(kActivations, text, "activation"); }
std::string to_string(Activation activation) { return enum_name(kActivations, activation); }
Init parse_init(const std::string& text) { return parse_enum(kInits, text, "init"); }
std::string to_string(Init init) { return enum_name(kInits, init); }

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
