// The "mlp" checkpoint format: the spec (layer widths, activations, init) and the weights, not the gradients.
#include <stdexcept>

#include "surf/common/check.h"
#include "surf/nn/mlp.h"
#include "surf/nn/serialize.h"

namespace surf::nn {

namespace {

constexpr uint32_t kMlpFileVersion = 1;

void write_spec(BinaryWriter& out, const MlpSpec& spec) {
  out.u32("input_dim", static_cast<uint32_t>(spec.input_dim));
  out.u32("num_hidden", static_cast<uint32_t>(spec.hidden.size()));
  for (int width : spec.hidden) out.u32("hidden", static_cast<uint32_t>(width));
  out.u32("output_dim", static_cast<uint32_t>(spec.output_dim));
  out.text("hidden_activation", to_string(spec.hidden_activation));
  out.text("output_activation", to_string(spec.output_activation));
  out.text("init", to_string(spec.init));
}

MlpSpec read_spec(BinaryReader& in) {
  MlpSpec spec;
  spec.input_dim = static_cast<int>(in.u32("input_dim"));
  const uint32_t num_hidden = in.u32("num_hidden");
  if (num_hidden > 1000) throw std::runtime_error("checkpoint: corrupt MLP spec (hidden layer count)");
  for (uint32_t i = 0; i < num_hidden; ++i) spec.hidden.push_back(static_cast<int>(in.u32("hidden")));
  spec.output_dim = static_cast<int>(in.u32("output_dim"));
  try {
    spec.hidden_activation = parse_activation(in.text("hidden_activation"));
    spec.output_activation = parse_activation(in.text("output_activation"));
    spec.init = parse_init(in.text("init"));
    spec.validate();
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(str("checkpoint: corrupt MLP spec: ", e.what()));
  }
  return spec;
}

}  // namespace

void Mlp::write(BinaryWriter& out) const {
  out.text("net", "mlp");
  write_spec(out, spec());
  for (const Parameter* p : parameters()) out.matrix(p->name(), p->value());
}

void Mlp::read(BinaryReader& in) {
  if (in.text("net") != "mlp") throw std::runtime_error("checkpoint: expected an MLP");
  const MlpSpec stored = read_spec(in);
  if (stored != spec()) {
    throw std::runtime_error(str("checkpoint: MLP architecture mismatch: file has ", stored.describe(),
                                 ", this net is ", spec().describe()));
  }
  std::vector<Matrix> values;
  for (const Parameter* p : parameters()) {
    Matrix value;
    in.matrix(p->name(), value, p->value().rows(), p->value().cols());
    if (!value.allFinite()) throw std::runtime_error(str("checkpoint: '", p->name(), "' holds NaN/inf"));
    values.push_back(std::move(value));
  }
  auto mine = parameters();
  for (size_t i = 0; i < mine.size(); ++i) mine[i]->mutable_value() = std::move(values[i]);
}

void Mlp::save(const std::string& path) const {
  BinaryWriter out;
  write(out);
  out.save(path, "mlp", kMlpFileVersion);
}

void Mlp::load(const std::string& path) {
  BinaryReader in(path, "mlp", kMlpFileVersion);
  read(in);
  in.expect_end();
}

Mlp Mlp::from_file(const std::string& path, Precision precision) {
  BinaryReader probe(path, "mlp", kMlpFileVersion);
  if (probe.text("net") != "mlp") throw std::runtime_error(str("checkpoint '", path, "': expected an MLP"));
  const MlpSpec spec = read_spec(probe);
  Rng rng(0);
  Mlp net(spec, rng, precision);
  net.load(path);
  return net;
}

}  // namespace surf::nn
