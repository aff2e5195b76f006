// SURF-pixel's reward model (spec/pixels.md §5): an ensemble whose members each own a DrQ-v2 conv encoder (no
// trunk, no LayerNorm) on the uint8 frame stack before an action, the flattened features concatenated with the
// action, then Linear(256) ReLU Linear(256) ReLU Linear(1) tanh, so r̂ in (-1, 1) per agent step. One Adam over
// every member (lr 3e-5). A training iteration takes each member in turn: zero ALL gradients, that member's
// forward and backward of the Bradley-Terry loss on summed segment rewards, one Adam step; so the idle members
// also move by their decaying Adam momentum, as S does under PyTorch 1.9. Pixel PEBBLE uses it in the loop
// (docs/pixels.md).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "surf/nn/drq_encoder.h"
#include "surf/nn/tensor.h"

namespace surf::reward {

struct PixelRewardConfig {
  nn::DrqEncoderSpec encoder;      // 9x84x84 by default
  int action_dim = 0;              // required
  int members = 3;
  std::vector<int> hidden = {256, 256};
  float lr = 3e-5f;                // S README reward_lr
  // Pairs per forward/backward pass of a loss (member_passes): bounds the activations a member keeps, which grow
  // with the rows of one pass (≈ 3.5 MB per 84x84 row measured; a SURF-pixel minibatch of 16 + 16 pairs of 54
  // steps is 3456 rows). The gradients are the same sums in another order: passes change results by rounding.
  int pass_pairs = 1;
  // fp32 as S; bf16 (pixels.reward_precision, ours): the encoder's convs and the head's products in bf16 with
  // fp32 parameters, gradients and Adam, as the bf16 agent (docs/pixels.md). kAuto is refused: say which.
  nn::Precision precision = nn::Precision::kFp32;
  void validate() const;           // throws std::invalid_argument naming the bad field
};

// Pairs of segments of `length` steps each: row p * length + i of `first` is step i of pair p's first segment (the
// stack before the action, encoder input_size() bytes, and the action). labels[p] = 1 when the second segment is
// preferred, 0 otherwise.
struct PixelSegmentPairs {
  int pairs = 0, length = 0;
  std::vector<std::uint8_t> first_stacks, second_stacks;
  nn::Matrix first_actions, second_actions;  // [pairs * length, action_dim]
  std::vector<int> labels;
};

struct PixelRewardStats {
  double loss = 0.0;      // mean over members of the mean CE over pairs
  double accuracy = 0.0;  // mean over members of the share of pairs whose larger summed r̂ is the label's
};

class PixelRewardModel {
 public:
  PixelRewardModel(const PixelRewardConfig& config, uint64_t seed);
  ~PixelRewardModel();
  PixelRewardModel(PixelRewardModel&&) noexcept;
  PixelRewardModel& operator=(PixelRewardModel&&) noexcept;

  const PixelRewardConfig& config() const;
  // Member m's r̂ for n rows (stacks: n * input_size() bytes; actions [n, action_dim]) into `reward` [n, 1].
  void member_predict(int m, const std::uint8_t* stacks, const nn::Matrix& actions, nn::Matrix& reward);
  // The ensemble mean (what the agent stores), `chunk` rows per forward pass.
  void predict(const std::uint8_t* stacks, const nn::Matrix& actions, nn::Matrix& reward, int chunk = 256);

  // Member m's loss on `pairs` with its gradients ACCUMULATED (for gradient checks; no step). Returns the loss
  // and the member's accuracy.
  PixelRewardStats member_loss(int m, const PixelSegmentPairs& pairs);
  // One training iteration as above: each member in turn, 3 Adam steps for 3 members.
  PixelRewardStats train_step(const PixelSegmentPairs& pairs);

  // The pieces other losses are built from (SURF-pixel's, pixel_surf_loss.h). member_forward: member m's r̂ for n
  // rows, its activations cached; member_backward: ACCUMULATES member m's parameter gradients for dLoss/dr̂
  // `grad` [n, 1] of the last member_forward of that member. zero_grad: every member's gradients (as S's
  // optimizer.zero_grad over the ensemble); adam_step: one step of the one Adam over every member.
  const nn::Matrix& member_forward(int m, const std::uint8_t* stacks, const nn::Matrix& actions);
  void member_backward(int m, const nn::Matrix& grad);
  // Member m's forward and backward over `pairs` in passes of at most config().pass_pairs pairs. For each pass,
  // `loss` gets its first pair, its pair count, member m's r̂ of the pass's first and second segments as
  // [count, length] (row p = the pass's pair p) and fills dLoss/dr̂ in the same shape (zero on entry); the
  // parameter gradients ACCUMULATE over the passes. So the loss must be a sum over pairs, each pass scaled by its
  // share of the batch, as every loss here is (a mean over the pairs). `pairs.labels` is not read.
  using PassReturns = Eigen::Map<const nn::Matrix>;
  using PassGrads = Eigen::Map<nn::Matrix>;
  using PassLoss = std::function<void(int begin, int count, const PassReturns& first, const PassReturns& second,
                                      PassGrads& grad_first, PassGrads& grad_second)>;
  void member_passes(int m, const PixelSegmentPairs& pairs, const PassLoss& loss);
  // Frees every member's cached activations (the loop calls it after each feedback session: the model is idle
  // for thousands of steps in between); the next forward allocates them again.
  void release_workspaces();
  void zero_grad();
  void adam_step();
  // Member m's parameters (its encoder's, then its head's).
  std::vector<nn::Parameter*> parameters(int m);
  int64_t adam_steps() const;

  // Versioned "pixel_reward" checkpoint of every member and the Adam state; load() requires the same shapes.
  void save(const std::string& path) const;
  void load(const std::string& path);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace surf::reward
