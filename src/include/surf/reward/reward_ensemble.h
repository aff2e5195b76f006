// The reward model (spec §2): an ensemble of MLPs r_psi(obs‖action) -> (-1, 1) under one shared Adam. The
// agent's reward is the ensemble mean; members also give per-member segment returns for query selection.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "surf/common/rng.h"
#include "surf/nn/adam.h"
#include "surf/nn/mlp.h"
#include "surf/reward/query_selection.h"
#include "surf/reward/segment_pairs.h"

namespace surf::reward {

struct RewardEnsembleConfig {
  int obs_dim = 0;
  int action_dim = 0;
  int members = 3;
  std::vector<int> hidden = {256, 256, 256};  // "3-layer MLP" of the paper = 3 hidden layers
  nn::Activation hidden_activation = nn::Activation::kLeakyRelu;  // slope 0.01
  nn::Activation output_activation = nn::Activation::kTanh;
  float lr = 3e-4f;
  nn::Precision precision = nn::Precision::kAuto;
  // Rows per inference call. Inputs longer than this run in chunks, the last one zero-padded to a full chunk
  // (one compiled shape for bulk relabelling); shorter inputs run as they are.
  int predict_chunk = 8192;

  int input_dim() const { return obs_dim + action_dim; }
  nn::MlpSpec member_spec() const;
  void validate() const;
};

class RewardEnsemble {
 public:
  // Members initialised in order from `rng` (PyTorch-default init), then one Adam over all their parameters.
  RewardEnsemble(const RewardEnsembleConfig& config, Rng& rng);
  RewardEnsemble(const RewardEnsemble&) = delete;
  RewardEnsemble& operator=(const RewardEnsemble&) = delete;

  const RewardEnsembleConfig& config() const { return config_; }
  int size() const { return static_cast<int>(members_.size()); }
  nn::Mlp& member(int i);
  nn::Adam& optimizer() { return *optimizer_; }
  nn::Precision precision() const { return members_.front().precision(); }

  // Per-step reward for the agent: mean over members of r_psi, for feature rows [n, obs_dim + action_dim].
  Eigen::VectorXf predict(const Matrix& features);
  // The same mean (bit for bit) and the population std (ddof 0) over members of r_psi: RUNE's bonus.
  void predict_mean_std(const Matrix& features, Eigen::VectorXf& mean, Eigen::VectorXf& spread);
  // Same from separate row-major obs [n, obs_dim] and actions [n, action_dim] arrays (e.g. a replay buffer);
  // writes n rewards, and n stds into `bonus` when it is given. Throws on NaN input.
  void predict(const float* obs, const float* actions, int64_t n, float* rewards, float* bonus = nullptr);
  // One member's per-step rewards.
  Eigen::VectorXf member_rewards(int member, const Matrix& features);
  // Per-member returns over the WHOLE segments of every pair: [members, n] each (for query scores).
  void segment_returns(const SegmentPairs& pairs, MemberReturns& first, MemberReturns& second);

  // Versioned checkpoint (kind "reward_ensemble"): config dims, every member, the Adam state.
  void save(const std::string& path) const;
  // Requires a file written by an ensemble of the same configuration (members, dims, layers).
  void load(const std::string& path);

 private:
  // Runs every member over `features` (rows) in padded chunks and calls sink(member, row0, outputs, rows).
  template <typename Sink>
  void for_each_member_chunk(const Matrix& features, Sink&& sink);

  RewardEnsembleConfig config_;
  std::vector<nn::Mlp> members_;
  std::unique_ptr<nn::Adam> optimizer_;
  Matrix chunk_input_, chunk_output_;
};

}  // namespace surf::reward
