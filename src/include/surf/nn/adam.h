// Adam (PyTorch semantics: bias-corrected, eps outside the sqrt, no weight decay) over any list of
// parameters, e.g. all members of an ensemble under one optimiser.
#pragma once

#include <string>
#include <vector>

#include "surf/nn/tensor.h"

namespace surf::nn {

class BinaryWriter;
class BinaryReader;

struct AdamConfig {
  float lr = 1e-3f;
  float beta1 = 0.9f;
  float beta2 = 0.999f;
  float eps = 1e-8f;
  void validate() const;
};

class Adam {
 public:
  // The parameters must outlive the optimiser. Throws on an empty list or null pointers.
  Adam(std::vector<Parameter*> parameters, const AdamConfig& config);

  // One update from the accumulated gradients (throws if a gradient is non-finite; nothing is changed then).
  void step();
  // step() in parts, for updating disjoint parameter ranges on different threads: begin_step() once (checks
  // every gradient, advances the step count), then apply_step(begin, end) over parameter index ranges that
  // together cover [0, num_parameters()) once, concurrently if wanted. Same result as step().
  void begin_step();
  void apply_step(size_t begin, size_t end);
  size_t num_parameters() const { return parameters_.size(); }
  void zero_grad();  // zeroes every parameter's gradient
  int64_t steps() const { return steps_; }
  const AdamConfig& config() const { return config_; }
  void set_lr(float lr);

  // Saves / restores moments and step count. read() checks the parameter count and every shape.
  void write(BinaryWriter& out) const;
  void read(BinaryReader& in);

 private:
  std::vector<Parameter*> parameters_;
  std::vector<Matrix> first_moment_;
  std::vector<Matrix> second_moment_;
  AdamConfig config_;
  int64_t steps_ = 0;
};

}  // namespace surf::nn
