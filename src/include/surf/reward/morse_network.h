// PPE's coverage estimate (docs/ppe.md §2): a Morse network f_phi(s, a) -> R^A with the RBF kernel
// K(z1, z2) = exp(-(lambda/2) |z1 - z2|^2) and the uncertainty M(s, a) = 1 - K(f(s, a), a): near 0 on the
// labelled (s, a) it was trained on, near 1 away from them. Inputs are feature rows obs‖action, the layout of
// SegmentPairs and the episode store.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "surf/common/rng.h"
#include "surf/nn/adam.h"
#include "surf/nn/mlp.h"
#include "surf/reward/pair_store.h"
#include "surf/reward/segment_pairs.h"

namespace surf::reward {

struct MorseConfig {
  int obs_dim = 0;
  int action_dim = 0;
  std::vector<int> hidden = {256, 256, 256};  // PPE Tab. 11: 3x256
  nn::Activation hidden_activation = nn::Activation::kRelu;
  float lambda = 5.0f;              // kernel scale (PPE Tab. 11)
  int uniform_actions = 10;         // M: uniform actions per state in the negative term (our choice)
  int batch_size = 256;             // labelled (s, a) rows per iteration (our choice)
  float lr = 3e-4f;                 // Adam (our choice, the reward model's)
  float action_low = -1.0f, action_high = 1.0f;  // the box the uniform actions are drawn from (SAC's)
  nn::Precision precision = nn::Precision::kAuto;

  int input_dim() const { return obs_dim + action_dim; }
  nn::MlpSpec spec() const;
  void validate() const;  // throws std::invalid_argument naming the field
};

struct MorseTrainStats {
  int iterations = 0;
  double first_loss = 0, last_loss = 0;  // L(phi) of the first and last minibatch
  double positive_uncertainty = 0;       // mean M on the last minibatch's labelled rows
  double negative_uncertainty = 0;       // mean M on its uniform-action rows
};

// L(phi) of one minibatch and its gradient w.r.t. the network output (exposed for tests and cost estimates).
// `output` = f(input) for rows [positives; negatives], `actions` = the action columns of those rows; the first
// `positives` rows are labelled data (weight 1/P each in -log K), the rest uniform-action rows (weight 1/Q each
// in K). Returns L and writes dL/d(output).
double morse_loss(const Matrix& output, const Matrix& actions, int positives, float lambda, Matrix& grad_output);

class MorseNetwork {
 public:
  // Weights from `rng` (orthogonal init; deterministic for a seed), then an Adam over them.
  MorseNetwork(const MorseConfig& config, Rng& rng);
  MorseNetwork(const MorseNetwork& other);
  MorseNetwork& operator=(const MorseNetwork&) = delete;

  const MorseConfig& config() const { return config_; }
  nn::Mlp& net() { return net_; }
  int64_t iterations_trained() const { return iterations_; }
  bool trained() const { return iterations_ > 0; }

  // `iterations` Adam steps on minibatches of config.batch_size rows drawn uniformly with replacement from
  // `features` [N, obs+act] (e.g. every step of the labelled segments), each state also paired with
  // config.uniform_actions actions ~ U[low, high]^A. Throws on an empty set or wrong width.
  MorseTrainStats train(const Matrix& features, int iterations, Rng& rng);
  // Every step of both segments of every labelled pair, rows in pair order (the training set of PPE, D_p).
  static Matrix labelled_steps(const SegmentPairs& pairs);
  // The same over every pair of the labelled store (oldest first), what the loop passes to train().
  static Matrix labelled_steps(const PairStore& labelled);

  // M(s, a) for feature rows [n, obs+act] -> [n]. Uses the inference path (training state untouched).
  Eigen::VectorXf uncertainty(const Matrix& features);
  // d M / d a at each row: [n, action_dim], analytic through the network's input gradient.
  Matrix action_gradient(const Matrix& features);
  // The loss L(phi) on a fixed minibatch (labelled rows, then uniform-action rows) without updating; with
  // `accumulate_grad` its parameter gradient is added to the net's gradients (tests compare it with finite
  // differences).
  double loss(const Matrix& positive_rows, const Matrix& negative_rows, bool accumulate_grad);

  // Nested in another checkpoint (spec, weights, Adam, iteration count) or as a standalone file of kind
  // "morse_network". read() needs the same configuration; on error this network is unchanged.
  void write(nn::BinaryWriter& out) const;
  void read(nn::BinaryReader& in);
  void save(const std::string& path) const;
  void load(const std::string& path);

 private:
  // Copies weights, Adam state and iteration count from a network of the same configuration.
  void adopt(const MorseNetwork& other);
  void check_features(const Matrix& features, const char* what) const;
  // Fills the training minibatch rows: [positives; negatives] with the states repeated per uniform action.
  void draw_minibatch(const Matrix& features, Rng& rng);

  MorseConfig config_;
  nn::Mlp net_;
  std::unique_ptr<nn::Adam> optimizer_;
  int64_t iterations_ = 0;
  Matrix batch_rows_, batch_actions_, grad_output_;
};

}  // namespace surf::reward
