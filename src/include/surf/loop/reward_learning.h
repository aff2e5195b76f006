// What the experiment loop needs from the reward-learning side of a PEBBLE / SURF run, so that the same loop
// runs with the learner in process (PreferenceLearner) or in another process (the ROS agent node's client of
// the reward node).
#pragma once

#include <deque>
#include <functional>
#include <limits>
#include <mutex>
#include <string>

#include <Eigen/Core>

#include "surf/reward/morse_network.h"
#include "surf/reward/reward_update.h"
#include "surf/rl/replay_buffer.h"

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
  double seconds = 0.0;    // wall time from sampling the queries to the trained model (teacher time included)
  // How well the reward model orders unseen behaviour: its preference accuracy against the true reward on
  // kModelScorePairs fresh pairs of `feedback.segment` steps from the episode store (the agent's recent episodes),
  // with the model before and after this round's update; NaN when not measured (no update, no episode).
  double model_accuracy_before = std::numeric_limits<double>::quiet_NaN();
  double model_accuracy_after = std::numeric_limits<double>::quiet_NaN();
  // What the round asked (issue 18's "query quality"), over its queries whose true returns differ on the
  // labelled window; NaN when there are none or the learner does not measure it (pixel runs):
  // - query_model_accuracy: the model's accuracy on them before the update (low: they told it something new);
  // - query_reward_gap: the mean |true return difference| of the pair per labelled step;
  // - query_episode_age: the mean age of their segments in complete episodes before the newest one when the
  //   round opened (0: the latest; QPA's "policy-aligned" queries are young).
  double query_model_accuracy = std::numeric_limits<double>::quiet_NaN();
  double query_reward_gap = std::numeric_limits<double>::quiet_NaN();
  double query_episode_age = std::numeric_limits<double>::quiet_NaN();
  // How well the labels (this round's included) cover where the policy goes now: the mean distance from the
  // states of its latest 10 episodes to the nearest labelled state, in those states' per-dimension std
  // (reward/label_coverage.h); NaN when not measured (pixel runs).
  double label_distance = std::numeric_limits<double>::quiet_NaN();
};
constexpr int kModelScorePairs = 1000;

// What a reward learner is doing inside a feedback round, for progress lines, the agent's status and the GUI.
// Reports change nothing in the run.
enum class LearnerStage { kTeacher, kTraining };
const char* to_string(LearnerStage stage);  // "teacher" | "training"

struct LearnerProgress {
  int round = 0;  // 0-based
  LearnerStage stage = LearnerStage::kTeacher;
  int asked = 0, answered = 0;                 // kTeacher: queries out, answers in so far
  int64_t steps_done = 0, steps_planned = 0;   // kTraining: reward-model Adam steps
  double accuracy = std::numeric_limits<double>::quiet_NaN();  // kTraining: running training accuracy
  double stage_seconds = 0.0;                  // wall time since the stage began
  // kTraining: the remaining steps at the rate so far (PEBBLE's early stop may end sooner); NaN when unknown.
  double eta_seconds() const;
};
using LearnerProgressSink = std::function<void(const LearnerProgress&)>;

class RewardLearning {
 public:
  virtual ~RewardLearning() = default;
  // One environment step of the current training episode (true reward); `done` closes the episode.
  virtual void add_step(const Eigen::VectorXf& obs, const Eigen::VectorXf& action, float true_reward, bool done) = 0;
  // One feedback round of at most `max_queries` queries; `recent_true_returns` sets scripted teachers'
  // thresholds. Returns when the reward model is trained.
  virtual FeedbackRoundStats feedback_round(int max_queries, const std::deque<double>& recent_true_returns) = 0;
  // r_hat(obs, action): the ensemble mean.
  virtual float predict(const Eigen::VectorXf& obs, const Eigen::VectorXf& action) = 0;
  // RUNE: the ensemble mean and, in `bonus`, the population std over the members' r_hat_i. Learners that do not
  // provide per-member rewards throw (this default).
  virtual float predict_with_bonus(const Eigen::VectorXf& obs, const Eigen::VectorXf& action, float& bonus);
  // Rewrites every reward in the replay buffer with the ensemble mean; a buffer with a bonus column (RUNE) gets
  // the members' std there too (learners without per-member rewards must refuse such a buffer).
  virtual void relabel(rl::ReplayBuffer& buffer) = 0;
  // Asynchronous learners: true once when a model trained since the last call has been installed (the loop then
  // relabels the replay buffer). In process and synchronous: always false.
  virtual bool take_new_model() { return false; }
  // PPE: the Morse network as of the last installed model, for EXT (null: this learner provides none).
  virtual const reward::MorseNetwork* coverage_model() const { return nullptr; }
  virtual int rounds() const = 0;
  virtual int total_feedback() const = 0;
  virtual int labelled_feedback() const = 0;
  // Whatever the learner can save for a checkpoint, under `prefix` (prefix + "reward.ckpt", ...).
  virtual void save(const std::string& prefix) const = 0;
  // Restores what save() wrote (to resume a run). Learners that cannot resume throw (this default).
  virtual void load(const std::string& prefix);
  // Where progress inside feedback rounds goes (null: nowhere). Learners call it often; sinks throttle. A remote
  // learner reports from its message thread, so setting and reporting are serialised.
  void set_progress_sink(LearnerProgressSink sink) {
    std::lock_guard<std::mutex> lock(progress_mutex_);
    progress_ = std::move(sink);
  }

 protected:
  void report(const LearnerProgress& p) const {
    std::lock_guard<std::mutex> lock(progress_mutex_);
    if (progress_) progress_(p);
  }

 private:
  mutable std::mutex progress_mutex_;
  LearnerProgressSink progress_;
};

// The seed of the learner's random stream in a run of `run_seed`: the second split of Rng(run_seed), exactly
// as Experiment draws it (after the agent's), so a learner in another process draws the same numbers.
uint64_t learner_stream_seed(uint64_t run_seed);

}  // namespace surf
