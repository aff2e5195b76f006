// 2-D convolution without padding (DrQ-v2's layers), forward and backward on oneDNN, with an optional fused
// ReLU. Activations are batches of NCHW images flattened into the rows of a Matrix: [batch, C*H*W].
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "surf/common/rng.h"
#include "surf/nn/precision.h"
#include "surf/nn/tensor.h"

namespace surf::nn {

class BinaryWriter;
class BinaryReader;

// Where the convolution primitives compute. kPlain: on NCHW / OIHW directly. kBlocked: on the channel-blocked
// layouts oneDNN prefers for this CPU (e.g. nChw8c on AVX2). kChannelsLast: on NHWC (faster than padded blocks
// for a first layer with few input channels). Reorders to and from NCHW at the layer's boundaries unless told
// otherwise (ConvBoundary). Results agree to rounding; the speed differs (docs/nn.md).
enum class ConvLayout { kPlain, kBlocked, kChannelsLast };
ConvLayout parse_conv_layout(const std::string& text);  // "plain" | "blocked" | "channels_last"
std::string to_string(ConvLayout layout);

// The layout of the Matrix a layer reads (input and its gradient) or writes (output and its gradient), for
// chaining layers without reorders: kNchw (the default), kNhwc, or kNative (whatever the primitives compute
// on; fp32 and unpadded only, else NCHW). Same element count in every case.
enum class ConvBoundary { kNchw, kNhwc, kNative };

// The channel block of kBlocked's layouts on this CPU as oneDNN picks them (8 on AVX2, 16 on AVX-512): layers
// whose channel counts are multiples of it hand activations to each other without padding or reorders.
int blocked_channel_block();

struct Conv2dSpec {
  int in_channels = 0, out_channels = 0;
  int height = 0, width = 0;  // input size (fixed per layer: the primitives are built for it)
  int kernel = 3, stride = 1;  // square kernel, no padding
  bool relu = false;           // ReLU after the bias (fused into the forward primitive)

  void validate() const;  // throws std::invalid_argument naming the bad field
  int out_height() const { return (height - kernel) / stride + 1; }
  int out_width() const { return (width - kernel) / stride + 1; }
  int64_t input_size() const { return static_cast<int64_t>(in_channels) * height * width; }
  int64_t output_size() const { return static_cast<int64_t>(out_channels) * out_height() * out_width(); }
  int64_t num_parameters() const;
  int64_t macs_per_sample() const;  // multiply-adds of one forward pass per image; FLOP = 2x this
  std::string describe() const;     // e.g. "conv 9x84x84 -> 32x41x41 k3 s2 relu"
  bool operator==(const Conv2dSpec& other) const;
  bool operator!=(const Conv2dSpec& other) const { return !(*this == other); }
};

class Conv2d {
 public:
  // Weights orthogonal (PyTorch orthogonal_ on the [out, in*k*k] view) times `gain`, bias zero: DrQ-v2's
  // conv init uses gain sqrt(2). Precision kAuto resolves per resolve() (bf16 throws where the CPU lacks it).
  Conv2d(const Conv2dSpec& spec, Rng& rng, double gain = 1.0, Precision precision = Precision::kAuto,
         ConvLayout layout = ConvLayout::kBlocked);
  ~Conv2d();
  Conv2d(Conv2d&&) noexcept;
  Conv2d& operator=(Conv2d&&) noexcept;
  Conv2d(const Conv2d&) = delete;
  Conv2d& operator=(const Conv2d&) = delete;

  const Conv2dSpec& spec() const;
  Precision precision() const;
  ConvLayout layout() const;
  // Caps the threads of this layer's primitives (0 = threading.h's global setting); drops cached primitives.
  void set_max_threads(int threads);

  // input [batch, C*H*W] -> output [batch, O*OH*OW], valid until the next forward(). Caches what backward needs
  // (a copy of the input, as Mlp does).
  const Matrix& forward(const Matrix& input);
  // The same without the copy (tens of MB per layer at batch 256): `input` must stay alive and unchanged until
  // backward() has run. For callers that own the buffers (DrqEncoder).
  const Matrix& forward_no_copy(const Matrix& input);
  // Backward of the last forward(). Parameter gradients are ACCUMULATED. With want_input_grad, returns
  // dL/d(input) [batch, C*H*W] (valid until the next backward()); otherwise an empty matrix, and the
  // backward-data convolution is skipped (a first layer on data).
  const Matrix& backward(const Matrix& grad_output, bool want_input_grad = true);

  void zero_grad();
  void release_workspaces();
  // weight [out, in*k*k] (OIHW flattened), bias [1, out]; stable pointers for the layer's lifetime.
  std::vector<Parameter*> parameters();
  std::vector<const Parameter*> parameters() const;
  void copy_from(const Conv2d& other);
  // For chaining layers without reorders (DrqEncoder): the layouts of the input (and its gradient) and the
  // output (and its gradient). fp32 layers keep Matrices in those layouts; bf16 layers chain through the
  // *_bf16_chained calls below. Drops cached primitives. Use only between layers that agree (chains_after()).
  void set_boundaries(ConvBoundary input, ConvBoundary output);
  // bf16 layers chained natively (blocked layout): activations and their gradients pass between layers as
  // bf16 in oneDNN's own layout, with no fp32 copies, conversions or reorders in between. The values equal
  // those of the Matrix path, which rounds every layer's input to bf16 anyway.
  // Builds this batch size's primitives, so chains_after() can be asked before running the layer.
  void prepare(int64_t batch);
  // input: bf16, batch images in this layer's input layout (native at a kNative boundary, else NCHW); it must
  // stay alive and unchanged until backward. Returns the output: bf16 in the native layout where
  // non_nchw_output(), else the fp32 NCHW output(). Valid until the next forward.
  const void* forward_bf16_chained(const uint16_t* input, int64_t batch);
  // grad_output: in the output's form (bf16 native, or fp32 NCHW). Accumulates the parameter gradients and,
  // with want_input_grad (native input only), returns dL/d(input) as bf16 in the input's layout.
  const uint16_t* backward_bf16_chained(const void* grad_output, bool want_input_grad);
  // The last forward's output as an fp32 NCHW Matrix (empty for a bf16 layer with a native output).
  const Matrix& output() const;
  // True when, at the batch size of the last forward, `previous`'s output layout is this layer's input layout.
  bool chains_after(const Conv2d& previous) const;
  // Whether the last forward's input / output were in a layout other than NCHW.
  bool non_nchw_input() const;
  bool non_nchw_output() const;
  // oneDNN implementations of the cached primitives ("fwd / bwd_data / bwd_weights"), "" before forward.
  std::string kernels() const;

  // Spec + weights; read() requires the stored spec to equal this layer's.
  void write(BinaryWriter& out) const;
  void read(BinaryReader& in);

 private:
  const Matrix& run_forward(const Matrix& input, bool copy);
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace surf::nn
