// The reward-learning side of a PEBBLE / SURF run (spec §1-5): the episode store queries are cut from, the
// labelled and unlabelled pair stores, the reward ensemble and one feedback round (sample, ask, train).
#pragma once

#include <chrono>
#include <deque>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "surf/common/rng.h"
#include "surf/common/segment_geometry.h"
#include "surf/loop/algorithm_configs.h"
#include "surf/loop/experiment_config.h"
#include "surf/loop/ppe_coverage.h"
#include "surf/loop/reward_learning.h"
#include "surf/reward/episode_store.h"
#include "surf/reward/pair_store.h"
#include "surf/reward/query_selection.h"
#include "surf/reward/reward_ensemble.h"
#include "surf/reward/reward_update.h"
#include "surf/rl/replay_buffer.h"
#include "surf/teacher/scripted_teacher.h"

namespace surf {

// One in-process feedback round's queries and the scripted teacher's answers, as the round reports them (before
// the reward model trains on them): what a data log keeps of a round.
struct RoundAnswers {
  int round = 0;               // 0-based
  uint64_t first_query_id = 1; // query i has id first_query_id + i: 1 + the queries asked before (a resume agrees)
  const reward::SegmentPairs* queries = nullptr;  // with their origins (episode number + start step)
  const std::vector<teacher::Preference>* answers = nullptr;  // one per query, same order
  std::string teacher;         // the B-Pref teacher's name (config.feedback.teacher)
  SegmentGeometry segment;     // the stored segments' length and judged window
};
using RoundAnswersSink = std::function<void(const RoundAnswers&)>;

class PreferenceLearner : public RewardLearning {
 public:
  // method "pebble" (segments of `segment` steps, epochs with early stop) or "surf" (segments of
  // segment + 2*window, pseudo-labels and crops as configured). `stream_seed` seeds the learner's draws
  // (queries, unlabelled pairs, training): learner_stream_seed(config.seed) in a run.
  PreferenceLearner(const ExperimentConfig& config, int obs_dim, int action_dim, int episode_length,
                    uint64_t stream_seed);

  // Records one environment step of the current episode (true reward); `done` closes it.
  void add_step(const Eigen::VectorXf& obs, const Eigen::VectorXf& action, float true_reward, bool done) override;

  // One feedback round in process (spec §1, §3, §4): begin_round, the scripted teacher of the config (thresholds
  // from `recent_true_returns`, draws from teacher_round_seed(config.seed, round)), complete_round.
  FeedbackRoundStats feedback_round(int max_queries, const std::deque<double>& recent_true_returns) override;
  // Where feedback_round reports its queries and answers (null: nowhere). Reporting draws nothing and changes
  // nothing in the round.
  void set_answers_sink(RoundAnswersSink sink) { answers_sink_ = std::move(sink); }

  // The two halves of a round, for a teacher elsewhere. begin_round samples at most `max_queries` queries
  // (uniformly at the first round, the configured scheme afterwards) and keeps them open; complete_round
  // takes one answer per open query (same order), stores the labels, samples SURF's unlabelled pairs, trains
  // the reward model when any label exists and closes the round.
  const reward::SegmentPairs& begin_round(int max_queries);
  // Why begin_round(max_queries) would refuse now ("" = it would open): a caller that records requests
  // (reward_node's journal) checks before recording one that can never replay.
  std::string round_refusal(int max_queries) const;
  FeedbackRoundStats complete_round(const std::vector<teacher::Preference>& answers);
  bool round_open() const { return round_open_; }
  const reward::SegmentPairs& open_queries() const { return open_queries_; }
  // The stored segments' shape: a teacher judges steps [label_start(), + label_steps) of each.
  const SegmentGeometry& segment() const { return segment_; }

  // r_hat(obs, action): the ensemble mean (inputs of one step).
  float predict(const Eigen::VectorXf& obs, const Eigen::VectorXf& action) override;
  // The same mean and, in `bonus`, the population std over members (RUNE).
  float predict_with_bonus(const Eigen::VectorXf& obs, const Eigen::VectorXf& action, float& bonus) override;
  // Rewrites every reward in the replay buffer with the ensemble mean (and its bonus column, if it has one, with
  // the members' std).
  void relabel(rl::ReplayBuffer& buffer) override;

  int rounds() const override { return rounds_; }
  int total_feedback() const override { return total_feedback_; }
  int labelled_feedback() const override { return labelled_feedback_; }
  int complete_episodes() const { return episodes_.num_episodes(); }
  const reward::EpisodeStore& episodes() const { return episodes_; }
  reward::RewardEnsemble& ensemble() { return *ensemble_; }
  const reward::PairStore& labelled() const { return labelled_; }
  // PPE's Morse network (null without ppe.morse) and the MDQ side of the learner.
  const reward::MorseNetwork* coverage_model() const override { return coverage_ ? &coverage_->morse() : nullptr; }
  const PpeCoverage* coverage() const { return coverage_.get(); }

  // Reward model + labelled / unlabelled pairs + episode store + learner.ckpt (random stream, counters),
  // under `prefix` (prefix + "reward.ckpt", ...). Not while a round is open.
  void save(const std::string& prefix) const override;
  // Restores all of it from a learner of the same method and dimensions (named error otherwise).
  void load(const std::string& prefix) override;

 private:
  // The round's query-quality figures (FeedbackRoundStats::query_*), with the model before its update.
  void measure_queries(const reward::SegmentPairs& queries, FeedbackRoundStats& stats);
  const ExperimentConfig config_;
  const bool surf_;
  const int obs_dim_, action_dim_, episode_length_;
  const SegmentGeometry segment_;
  const int segment_length_;  // segment_.stored_steps(): 50 PEBBLE, 60 SURF
  Rng rng_;
  std::unique_ptr<reward::RewardEnsemble> ensemble_;
  reward::EpisodeStore episodes_;
  reward::PairStore labelled_, unlabelled_;
  teacher::ScriptedTeacher teacher_;
  reward::QueryScheme scheme_;
  std::unique_ptr<PpeCoverage> coverage_;  // ppe.morse only
  int rounds_ = 0, total_feedback_ = 0, labelled_feedback_ = 0;
  bool round_open_ = false;
  reward::SegmentPairs open_queries_;
  int64_t open_newest_episode_ = -1;  // the newest complete episode's index when the round opened
  std::chrono::steady_clock::time_point round_start_;
  nn::Matrix step_features_;
  RoundAnswersSink answers_sink_;
};

}  // namespace surf
