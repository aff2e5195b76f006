// DrQ-v2's actor and critic over encoder features, and its losses (spec/pixels.md §2), as functions over the
// nets so tests can check every gradient against finite differences. The encoder is not in here: the agent
// (surf/rl/drqv2.h) runs it and hands its features in, and passes the critic loss's feature gradient back.
#pragma once

#include <vector>

#include "surf/common/rng.h"
#include "surf/nn/mlp.h"
#include "surf/nn/precision.h"
#include "surf/nn/tensor.h"
#include "surf/nn/trunk.h"

namespace surf::rl {

using nn::Matrix;

struct DrqNetShape {
  int input_dim = 39200;  // encoder features
  int feature_dim = 50;   // trunk output
  int hidden = 1024;      // both hidden layers of the policy and of each Q head
  int action_dim = 0;
  // DrQ-v2 uses ReLU; the gradient checks use tanh so that finite differences see no kinks.
  nn::Activation hidden_activation = nn::Activation::kRelu;

  void validate() const;  // throws std::invalid_argument naming the bad field
  bool operator==(const DrqNetShape& o) const;
  int64_t actor_macs_per_sample() const;   // trunk + policy, one forward pass
  int64_t critic_macs_per_sample() const;  // trunk + both heads, one forward pass
};

// Trunk (Linear -> LayerNorm -> tanh) -> Linear -> act -> Linear -> act -> Linear -> tanh = mu.
class DrqActor {
 public:
  DrqActor(const DrqNetShape& shape, Rng& rng, nn::Precision precision = nn::Precision::kFp32);

  const DrqNetShape& shape() const { return shape_; }
  // Training forward: mu [batch, action_dim], valid until the next forward(); caches for backward().
  const Matrix& forward(const Matrix& features);
  // Backward of the last forward(): accumulates the policy's and the trunk's gradients. The features are
  // detached (DrQ-v2's actor never trains the encoder), so no input gradient is formed.
  void backward(const Matrix& grad_mu);
  // Inference (acting, the critic target); leaves the training cache alone.
  void predict(const Matrix& features, Matrix& mu);

  void zero_grad();
  std::vector<nn::Parameter*> parameters();  // trunk's, then the policy's
  std::vector<const nn::Parameter*> parameters() const;
  void write(nn::BinaryWriter& out) const;
  void read(nn::BinaryReader& in);

 private:
  DrqNetShape shape_;
  nn::Trunk trunk_;
  nn::Mlp policy_;
  Matrix trunk_predicted_;
};

// Own trunk, then Q1 and Q2, each MLP(feature_dim + action_dim -> hidden -> hidden -> 1) on trunk(h) ‖ a.
class DrqCritic {
 public:
  DrqCritic(const DrqNetShape& shape, Rng& rng, nn::Precision precision = nn::Precision::kFp32);
  DrqCritic(const DrqCritic& other);  // deep copy, trunk included (the target critic)
  DrqCritic& operator=(const DrqCritic&) = delete;

  const DrqNetShape& shape() const { return shape_; }
  // Training forward of (features [batch, input_dim], action [batch, action_dim]); caches for the backwards.
  void forward(const Matrix& features, const Matrix& action);
  const Matrix& q1() const { return q1_out_; }  // [batch, 1] of the last forward()
  const Matrix& q2() const { return q2_out_; }
  // Backward of the last forward(): accumulates the heads' and the trunk's gradients. Returns dL/d(features)
  // (what the encoder's backward takes) when want_feature_grad, otherwise an empty matrix.
  const Matrix& backward(const Matrix& grad_q1, const Matrix& grad_q2, bool want_feature_grad);
  // dL/d(action) [batch, action_dim] of the last forward(), touching no parameter gradient (the actor loss).
  const Matrix& action_grad(const Matrix& grad_q1, const Matrix& grad_q2);
  void predict(const Matrix& features, const Matrix& action, Matrix& q1, Matrix& q2);

  void zero_grad();
  std::vector<nn::Parameter*> parameters();  // trunk's, Q1's, Q2's
  std::vector<const nn::Parameter*> parameters() const;
  void copy_from(const DrqCritic& other);
  void polyak_from(const DrqCritic& other, float tau);  // this <- tau other + (1 - tau) this, trunk included
  void write(nn::BinaryWriter& out) const;
  void read(nn::BinaryReader& in);

 private:
  void check_inputs(const Matrix& features, const Matrix& action, const char* what) const;
  DrqNetShape shape_;
  nn::Trunk trunk_;
  nn::Mlp head1_, head2_;
  Matrix joined_, q1_out_, q2_out_, grad_joined_, grad_action_, trunk_predicted_;
};

// DrQ-v2's TruncatedNormal sample: clamp(mu + clip(stddev * noise, ±clip), ±(1 - 1e-6)); clip <= 0: no clip
// (acting). The clamp passes the gradient straight through and the noise is data, so d action / d mu = 1.
void truncated_normal_sample(const Matrix& mu, float stddev, float clip, const Matrix& noise, Matrix& action);

// y = reward + discount * min(Q̄1, Q̄2)(h', a') with a' the actor's clipped sample at h' (noise [batch, da]).
// discount is the batch's γ^n column. No gradient anywhere.
void drqv2_critic_target(DrqActor& actor, DrqCritic& target_critic, const Matrix& next_features,
                         const Matrix& reward, const Matrix& discount, float stddev, float clip,
                         const Matrix& noise, Matrix& target);

struct DrqCriticLoss {
  double loss = 0;  // MSE(Q1, y) + MSE(Q2, y)
  double mean_q1 = 0, mean_q2 = 0, mean_target = 0;
};

// With backward: accumulates the critic's gradients and, when grad_features is given, writes dL/d(features)
// there for the encoder (the only loss the encoder learns from).
DrqCriticLoss drqv2_critic_loss(DrqCritic& critic, const Matrix& features, const Matrix& action,
                                const Matrix& target, bool backward, Matrix* grad_features = nullptr);

struct DrqActorLoss {
  double loss = 0;  // -mean min(Q1, Q2)(h, a); no entropy term
  double mean_min_q = 0;
};

// a = the actor's clipped sample at the (detached) features. With backward, accumulates the actor's gradients
// only: the critic's parameter gradients are left untouched.
DrqActorLoss drqv2_actor_loss(DrqActor& actor, DrqCritic& critic, const Matrix& features, float stddev,
                              float clip, const Matrix& noise, bool backward);

}  // namespace surf::rl
