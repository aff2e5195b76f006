// Dense multilayer perceptron with hand-chained batched forward/backward, matrix products on oneDNN.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "surf/common/rng.h"
#include "surf/nn/pair_runner.h"
#include "surf/nn/precision.h"
#include "surf/nn/tensor.h"

namespace surf::nn {

class BinaryWriter;
class BinaryReader;

enum class Activation { kIdentity, kRelu, kLeakyRelu, kTanh };  // LeakyReLU slope is 0.01 (PyTorch default)
enum class Init {
  kOrthogonal,    // orthogonal weights (gain 1), zero bias: the SAC nets of the reference
  kTorchDefault,  // PyTorch nn.Linear default: Kaiming-uniform(a=sqrt 5) = U(+-1/sqrt(fan_in)) weights and
                  // bias
};

Activation parse_activation(const std::string& text);  // "identity" | "relu" | "leaky_relu" | "tanh"
std::string to_string(Activation activation);
Init parse_init(const std::string& text);  // "orthogonal" | "torch_default"
std::string to_string(Init init);

struct MlpSpec {
  int input_dim = 0;
  std::vector<int> hidden;  // hidden layer widths; empty = a single Linear layer
  int output_dim = 0;
  Activation hidden_activation = Activation::kRelu;
  Activation output_activation = Activation::kIdentity;  // kIdentity or kTanh (bounded output)
  Init init = Init::kOrthogonal;

  void validate() const;  // throws std::invalid_argument naming the bad field
  int num_layers() const { return static_cast<int>(hidden.size()) + 1; }
  int64_t num_parameters() const;
  // Multiply-adds per sample of one forward pass (sum of in*out over layers); FLOP = 2x this.
  int64_t macs_per_sample() const;
  std::string describe() const;  // e.g. "30-256-256-1 relu/identity orthogonal"
  bool operator==(const MlpSpec& other) const;
  bool operator!=(const MlpSpec& other) const { return !(*this == other); }
};

// Which gradients backward() computes.
enum class GradMode {
  kAll,         // parameter gradients (accumulated) and dL/d(input)
  kParamsOnly,  // parameter gradients only (input is data): skips the first layer's input product
  kInputOnly,   // dL/d(input) only (e.g. the critic's action gradient in the actor loss): no parameter
                // products
};

class Mlp {
 public:
  // Initialises the weights from `rng` (deterministic for a given seed). Precision kAuto resolves per
  // resolve().
  Mlp(const MlpSpec& spec, Rng& rng, Precision precision = Precision::kAuto);
  ~Mlp();
  Mlp(Mlp&&) noexcept;
  Mlp& operator=(Mlp&&) noexcept;
  // Deep copy: same weights and precision, zero gradients, fresh workspaces.
  Mlp(const Mlp& other);
  Mlp& operator=(const Mlp& other);

  const MlpSpec& spec() const;
  Precision precision() const;  // resolved: kFp32 or kBf16
  // Caps the threads of this net's products (0 = the global setting of threading.h), e.g. 1 when two nets run
  // side by side on their own threads. Drops the cached primitives (they are rebuilt for the new count).
  void set_max_threads(int threads);
  int max_threads() const;

  // Training forward: input [batch, input_dim] -> output [batch, output_dim]. Caches the activations that
  // backward() needs. The returned reference stays valid until the next forward() on this net.
  const Matrix& forward(const Matrix& input);
  // Backward of the last forward(): grad_output = dL/d(output), [batch, output_dim]. Parameter gradients are
  // ACCUMULATED (call zero_grad() between steps). Returns dL/d(input) (empty matrix for kParamsOnly), valid
  // until the next backward().
  // With `runner`, each layer's weight-gradient and input-gradient products run through it (side by side on
  // two threads; same results): for nets whose products run on one thread.
  const Matrix& backward(const Matrix& grad_output, GradMode mode = GradMode::kAll, PairRunner* runner = nullptr);
  // backward(grad_output, kParamsOnly) over only the rows whose output gradient is not all zero (the others
  // add exactly zero to every parameter gradient): their cached activations are moved to the front of the
  // forward's buffers (no new memory) and the products run on that many rows. The same gradients up to the
  // order of the weight-gradient sums (the products' reduction length changes), so not always bitwise equal
  // to backward(); it is backward() when over 90 % of the rows are kept. Afterwards the forward's cache is
  // spent: the next backward needs a new forward().
  void backward_params_skipping_zero_rows(const Matrix& grad_output);
  // Inference forward into `output`; uses its own workspace, so the training cache is untouched.
  void predict(const Matrix& input, Matrix& output);
  Matrix predict(const Matrix& input);

  void zero_grad();
  // Frees the cached primitives and activation buffers of every batch size (they are rebuilt on demand). For
  // callers that ran a huge batch once (e.g. a relabel pass) and want the memory back.
  void release_workspaces();
  // W0, b0, W1, b1, ... (weights [out, in], biases [1, out]); stable pointers for the net's lifetime.
  std::vector<Parameter*> parameters();
  std::vector<const Parameter*> parameters() const;

  // Copies all parameter values from a net of the same spec (throws on mismatch).
  void copy_from(const Mlp& other);
  // this <- tau * other + (1 - tau) * this (Polyak averaging for target nets).
  void polyak_from(const Mlp& other, float tau);

  // Serialisation of spec + weights (not gradients). read() requires the stored spec to equal this net's
  // spec.
  void write(BinaryWriter& out) const;
  void read(BinaryReader& in);
  void save(const std::string& path) const;  // a standalone "mlp" checkpoint file
  void load(const std::string& path);
  // Reads a standalone file into a new net (its spec comes from the file).
  static Mlp from_file(const std::string& path, Precision precision = Precision::kAuto);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace surf::nn
