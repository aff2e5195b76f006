// Private to the loop module: the parts of a pixel run (observation = pixels; docs/pixels.md) that an
// Experiment holds instead of SAC and its state replay: the rendered task, the DrQ-v2 agent, the uint8 frame
// replay and the RNG that draws its minibatches; with their checkpoint files.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "surf/nn/serialize.h"

#include "surf/common/rng.h"
#include "surf/loop/experiment_config.h"
#include "surf/loop/pixel_labeller.h"
#include "surf/loop/pixel_preferences.h"
#include "surf/loop/pixel_scripted_teacher.h"
#include "surf/loop/pixel_surf.h"
#include "surf/loop/reward_learning.h"
#include "surf/reward/pixel_reward_model.h"
#include "surf/render/pixel_observation.h"
#include "surf/rl/drqv2.h"
#include "surf/rl/frame_replay.h"

namespace surf {

// The DrQ-v2 configuration of a pixel run (spec/pixels.md §2): uniform actions before schedule.seed_steps.
rl::DrqV2Config drqv2_config(const ExperimentConfig& config, int action_dim);
PixelOptions pixel_options(const ExperimentConfig& config);

class PixelRun {
 public:
  // Steps `env` (a PixelTask of config.task rendering here, or the ROS agent's frames from sim_node), made with
  // pixel_options(config) (std::invalid_argument otherwise); agent_seed and sample_seed come from the run's RNG.
  PixelRun(const ExperimentConfig& config, std::unique_ptr<PixelEnv> env, uint64_t agent_seed, uint64_t sample_seed);

  PixelEnv& env() { return env_; }
  rl::DrqV2Agent& agent() { return agent_; }
  const rl::FrameReplay& replay() const { return replay_; }

  // A training episode: reset the task and open a replay episode with its first frame.
  void begin_episode(uint64_t seed);
  // One training agent step with `action`: stored with r̂ (the reward model's ensemble mean on the stack the
  // action is taken on; the true reward without a model), the episode closed at its end. `model_reward` is r̂.
  PixelStep step(const Eigen::VectorXf& action, float& model_reward);
  // The update of agent step `step` when it is due (step >= seed_steps, step % update_every == 0, a complete
  // episode stored); returns whether one ran and fills `stats`. With qpa.hybrid_replay, after the first
  // session and while feedback remains, its minibatch is QPA's hybrid one (FrameReplay::sample_hybrid).
  bool update(int64_t step, rl::DrqV2UpdateStats& stats);

  // The updates right after SURF-pixel's critic reset: `n` back to back at `step` (spec §4, reset_update).
  void updates_after_reset(int64_t step, int n, rl::DrqV2UpdateStats& stats);

  // PEBBLE or SURF from pixels (pixel_run_preferences.cpp; config.method pebble or surf): the reward model, its
  // labelled pairs (SURF: and the unlabelled pool) and their RNG.
  void enable_preferences(const ExperimentConfig& config, uint64_t model_seed, uint64_t query_seed);
  bool learns_reward() const { return model_ != nullptr; }
  // Whether the next due update samples QPA's hybrid minibatch.
  bool hybrid_replay_due() const;
  // Who answers the sessions' queries (default: the perfect teacher, label_pixel_pairs, on the unchanged path).
  void set_labeller(PixelLabeller labeller) { labeller_ = std::move(labeller); }
  // One session: `queries` uniform pairs labelled by the labeller (unanswered ones are dropped but counted),
  // the reward training (PEBBLE-pixel's passes, or SURF-pixel's iterations with queries * unlabelled_ratio new
  // unlabelled pairs), then every stored step relabelled.
  // `training_seconds`: the reward model's share of the round (for the run's time split).
  // `recent_true_returns` (the run's last 10 episode returns) set a B-Pref teacher's skip / equal thresholds.
  FeedbackRoundStats feedback_round(int queries, double& training_seconds,
                                    const std::vector<double>& recent_true_returns);
  int total_feedback() const { return feedback_total_; }
  int labelled_feedback() const { return labelled_feedback_; }
  // SURF-pixel's pairs (the labelled ones kept within their capacity, the unlabelled pool), for tests.
  const std::vector<PixelPair>& labelled_pairs() const { return labelled_; }
  const std::vector<PixelPair>& unlabelled_pairs() const { return unlabelled_; }
  const reward::PixelRewardModel* reward_model() const { return model_.get(); }
  int rounds() const { return rounds_; }

  // agent.ckpt, replay.ckpt and pixel.ckpt (the rendered task's state and stack, the sampling RNG) under
  // `prefix` (a folder path ending in '/'). load() throws std::runtime_error naming the file on a mismatch.
  void save(const std::string& prefix) const;
  void load(const std::string& prefix);

 private:
  int64_t seed_steps_;
  std::unique_ptr<PixelEnv> owned_env_;
  PixelEnv& env_;
  rl::DrqV2Agent agent_;
  rl::FrameReplay replay_;
  Rng sample_rng_;
  rl::FrameBatch batch_;
  bool started_ = false;  // the task has been reset (it has a state to save)
  // PEBBLE from pixels (null model: the true reward).
  std::unique_ptr<reward::PixelRewardModel> model_;
  PixelQuerySpec query_;
  std::vector<PixelPair> labelled_;
  Rng query_rng_;
  int rounds_ = 0, max_passes_ = 0, reward_batch_ = 0, feedback_budget_ = 0;
  int feedback_total_ = 0;  // labels asked so far (SURF keeps at most labelled_capacity_ of them)
  int labelled_feedback_ = 0;  // of them answered with a label (the rest skipped)
  PixelLabeller labeller_;     // empty: the run's own teacher (teacher_, or the perfect one)
  std::unique_ptr<PixelScriptedTeacher> teacher_;  // feedback.teacher other than oracle
  void make_teacher(const ExperimentConfig& c);
  // QPA from pixels (qpa.hybrid_replay, qpa.augmentation on a PEBBLE-pixel base).
  bool hybrid_replay_ = false;
  double omega_ = 0.5;
  int hybrid_episodes_ = 10;  // n: the latest feedback.pool complete episodes
  bool crops_ = false;
  reward::QpaCropConfig crop_config_;
  // The labeller's answers for `asked` written into it; returns how many of them agree with the perfect teacher.
  int label_with_labeller(std::vector<PixelPair>& asked, int budget_left);
  // `labels` (one per pair: 0, 1 or kPixelNoLabel, else std::runtime_error) written into `asked`; the same count.
  int apply_labels(std::vector<PixelPair>& asked, const std::vector<int>& labels);
  // SURF from pixels (surf_ false: PEBBLE-pixel).
  bool surf_ = false;
  PixelSurfSpec surf_spec_;
  int unlabelled_ratio_ = 0;
  int64_t labelled_capacity_ = 0, unlabelled_capacity_ = 0;
  std::vector<PixelPair> unlabelled_;
  FeedbackRoundStats train_surf_round(int queries);
  nn::Matrix one_action_, one_reward_;
  void save_preferences(nn::BinaryWriter& out, const std::string& prefix) const;
  void load_preferences(nn::BinaryReader& in, const std::string& prefix);
};

}  // namespace surf
