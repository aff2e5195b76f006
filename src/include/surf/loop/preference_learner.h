// The reward-learning side of a PEBBLE / SURF run (spec §1-5): the episode store queries are cut from, the
// labelled and unlabelled pair stores, the reward ensemble and one feedback round (sample, ask, train).
#pragma once

#include <deque>
#include <memory>
#include <string>

#include "surf/common/rng.h"
#include "surf/loop/experiment_config.h"
#include "surf/reward/episode_store.h"
#include "surf/reward/pair_store.h"
#include "surf/reward/query_selection.h"
#include "surf/reward/reward_ensemble.h"
#include "surf/reward/reward_update.h"
#include "surf/rl/replay_buffer.h"
#include "surf/teacher/scripted_teacher.h"

namespace surf {

struct FeedbackRoundStats {
  int round = 0;           // 0-based
  int asked = 0;           // queries sent to the teacher (counts towards the budget even if skipped)
  int labelled = 0;        // labels stored (skips excluded)
  int total_feedback = 0;  // cumulative asked
  int labelled_feedback = 0;
  int unlabelled_pairs = 0;  // SURF: size of the unlabelled store after the round
  double teacher_agreement = 0.0;  // fraction of stored labels matching the true-return order (FIRST/SECOND only)
  reward::RewardUpdateStats update;
  double seconds = 0.0;
};

class PreferenceLearner {
 public:
  // method "pebble" (segments of `segment` steps, epochs with early stop) or "surf" (segments of
  // segment + 2*window, pseudo-labels and crops as configured).
  PreferenceLearner(const ExperimentConfig& config, int obs_dim, int action_dim, int episode_length, Rng& rng);

  // Records one environment step of the current episode (true reward); `done` closes it.
  void add_step(const Eigen::VectorXf& obs, const Eigen::VectorXf& action, float true_reward, bool done);

  // One feedback round of at most `max_queries` queries (spec §1, §3, §4): uniform sampling at the first round,
  // the configured scheme afterwards; thresholds of the teacher from `recent_true_returns`; the reward model is
  // trained when any label exists. Returns what happened.
  FeedbackRoundStats feedback_round(int max_queries, const std::deque<double>& recent_true_returns);

  // r_hat(obs, action): the ensemble mean (inputs of one step).
  float predict(const Eigen::VectorXf& obs, const Eigen::VectorXf& action);
  // Rewrites every reward in the replay buffer with the ensemble mean.
  void relabel(rl::ReplayBuffer& buffer);

  int rounds() const { return rounds_; }
  int total_feedback() const { return total_feedback_; }
  int labelled_feedback() const { return labelled_feedback_; }
  int complete_episodes() const { return episodes_.num_episodes(); }
  reward::RewardEnsemble& ensemble() { return *ensemble_; }
  const reward::PairStore& labelled() const { return labelled_; }

  // Reward model + labelled / unlabelled pairs + episode store, under `prefix` (prefix + "reward.ckpt", ...).
  void save(const std::string& prefix) const;

 private:
  const ExperimentConfig config_;
  const bool surf_;
  const int obs_dim_, action_dim_, episode_length_;
  const int segment_length_;  // stored segment length (50 PEBBLE, 60 SURF)
  Rng rng_;
  std::unique_ptr<reward::RewardEnsemble> ensemble_;
  reward::EpisodeStore episodes_;
  reward::PairStore labelled_, unlabelled_;
  teacher::ScriptedTeacher teacher_;
  reward::QueryScheme scheme_;
  int rounds_ = 0, total_feedback_ = 0, labelled_feedback_ = 0;
  nn::Matrix step_features_;
};

}  // namespace surf
