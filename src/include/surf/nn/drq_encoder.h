// DrQ-v2's pixel encoder: uint8 frame stacks [batch, C, H, W] scaled to x/255 - 0.5, then `layers` 3x3
// convolutions of `filters` channels, no padding, stride 2 then 1, a ReLU after each, flattened (NCHW order)
// to [batch, filters * OH * OW] (9x84x84 -> 32x35x35 = 39,200 features). Shared by the actor and critic
// trunks (surf/nn/trunk.h) and, one per member, by the pixel reward model.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "surf/common/rng.h"
#include "surf/nn/conv2d.h"
#include "surf/nn/precision.h"
#include "surf/nn/tensor.h"

namespace surf::nn {

class BinaryWriter;
class BinaryReader;

struct DrqEncoderSpec {
  int channels = 9, height = 84, width = 84;  // 3 stacked RGB frames
  int filters = 32, layers = 4, kernel = 3, first_stride = 2;

  void validate() const;  // throws std::invalid_argument naming the bad field (e.g. an image too small)
  Conv2dSpec conv(int layer) const;  // the spec of layer `layer` (0-based)
  int64_t input_size() const { return static_cast<int64_t>(channels) * height * width; }
  int64_t output_dim() const;  // flattened features
  int64_t num_parameters() const;
  int64_t macs_per_sample() const;  // one forward pass, all layers
  std::string describe() const;     // e.g. "drqv2 9x84x84 -> 32x35x35 (4 convs)"
  bool operator==(const DrqEncoderSpec& other) const;
  bool operator!=(const DrqEncoderSpec& other) const { return !(*this == other); }
};

class DrqEncoder {
 public:
  // Convs initialised orthogonal with gain sqrt(2), zero bias (DrQ-v2's weight_init).
  // The blocked layout chains the convs on oneDNN's layouts (fp32, or bf16 activations in bf16); fp32 with
  // first_conv_channels_last then runs the first conv
  // on NHWC instead of channel blocks padded from 9 to 16. Off by default: measured no faster here (the
  // conv itself gains, the transposing scale pass and the second conv's reorders cost as much; docs/nn.md).
  DrqEncoder(const DrqEncoderSpec& spec, Rng& rng, Precision precision = Precision::kAuto,
             ConvLayout layout = ConvLayout::kBlocked, bool first_conv_channels_last = false);
  ~DrqEncoder();
  DrqEncoder(DrqEncoder&&) noexcept;
  DrqEncoder& operator=(DrqEncoder&&) noexcept;

  const DrqEncoderSpec& spec() const;
  Precision precision() const;
  void set_max_threads(int threads);  // per layer, 0 = global (threading.h)

  // frames: batch * input_size() bytes, each sample C x H x W (channel-major). Returns [batch, output_dim()],
  // valid until the next forward(); caches what backward() needs (a forward used without gradient, e.g. on
  // next_obs, simply replaces the cache: run it before the one you differentiate).
  const Matrix& forward(const uint8_t* frames, int64_t batch);
  const Matrix& forward(const std::vector<uint8_t>& frames, int64_t batch);
  // Backward of the last forward(): accumulates every conv's gradients (the input is data: no input grad).
  void backward(const Matrix& grad_features);

  void zero_grad();
  void release_workspaces();
  // conv0.weight, conv0.bias, conv1.weight, ...; stable pointers.
  std::vector<Parameter*> parameters();
  std::vector<const Parameter*> parameters() const;
  void copy_from(const DrqEncoder& other);
  std::string kernels() const;  // per layer, one line each
  // True when, at the last forward's batch size, the convs passed activations and gradients to each other in
  // oneDNN's blocked layout without reorders (blocked layout, channel counts that fill whole blocks; in bf16
  // the activations between the layers are bf16).
  bool chains_natively() const;

  void write(BinaryWriter& out) const;
  void read(BinaryReader& in);  // requires the same spec

 private:
  const Matrix& forward_bf16_chained(const uint8_t* frames, int64_t batch);
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace surf::nn
