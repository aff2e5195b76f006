// One experiment of spec §1 (SAC with the true reward, PEBBLE or SURF) in one process: the schedule as a core
// step() that observers wrap for evaluation logging, progress, checkpoints, CSV files or ROS topics.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "surf/common/rng.h"
#include "surf/loop/experiment_config.h"
#include "surf/loop/feedback_plan.h"
#include "surf/loop/preference_learner.h"
#include "surf/loop/reward_learning.h"
#include "surf/loop/pixel_labeller.h"
#include "surf/render/pixel_env.h"
#include "surf/rl/replay_buffer.h"
#include "surf/rl/sac.h"
#include "surf/tasks/task.h"

namespace surf {

class ProximalBehaviour;
class PixelRun;
namespace rl {
class DrqV2Agent;
}

struct EpisodeSummary {
  int64_t step = 0;          // environment steps when the episode ended
  int episode = 0;           // 0-based
  double true_return = 0.0;  // sum of the task's reward
  double model_return = 0.0; // sum of the reward the agent learnt from (r_hat; = true return for sac)
  bool success = false;      // any step reported success
  bool diverged = false;
};

struct EvaluationSummary {
  int64_t step = 0;
  std::vector<double> returns;  // one per deterministic episode
  double mean_return = 0.0, std_return = 0.0;  // population std over the episodes
  double success_rate = 0.0;                    // percent of episodes with success at any step
  int total_feedback = 0, labelled_feedback = 0;
  double wall_seconds = 0.0;                    // since the experiment started
};

// One environment step of the training run, as observers see it (after the step).
struct TransitionRecord {
  int64_t step = 0;       // 0-based run step of this transition
  int episode = 0;        // 0-based training episode
  int episode_step = 0;   // 0-based step within the episode
  const Eigen::VectorXf* obs = nullptr;       // the observation the action was taken in
  const Eigen::VectorXf* action = nullptr;
  const Eigen::VectorXf* next_obs = nullptr;
  double true_reward = 0.0;
  float model_reward = 0.0f;  // what the replay buffer stored (r_hat, or the true reward for sac)
  bool success = false, time_limit = false, done = false;
  // The simulator state the action was taken in (restore it, apply `action`: `next_obs` and `true_reward`
  // again, bit for bit); null unless the observer's wants_sim_states() is true.
  const SimState* state_before = nullptr;
};

// Where this process's run time went, in seconds: the task's steps of training episodes, agent updates (SAC,
// pre-training and relabelling), feedback rounds (sampling, the teacher, reward training) and evaluations.
// Not checkpointed: a resumed run counts from its resume.
struct TimeSplit {
  double simulation = 0.0, agent_updates = 0.0, feedback_rounds = 0.0, evaluation = 0.0;
};

enum class Phase { kSeed, kPretrain, kTrain };
const char* to_string(Phase phase);

// Hooks around the core step. Defaults do nothing.
class ExperimentObserver {
 public:
  virtual ~ExperimentObserver() = default;
  virtual void on_episode(const EpisodeSummary&) {}
  virtual void on_evaluation(const EvaluationSummary&) {}
  virtual void on_feedback_round(int64_t /*step*/, const FeedbackRoundStats&) {}
  // An in-process round's queries and answers, asked at `step`, before its reward training (the round's
  // on_feedback_round follows). Not called for a learner in another process, nor in pixel runs.
  virtual void on_feedback_answers(int64_t /*step*/, const RoundAnswers&) {}
  // Inside a feedback round: the teacher's answers coming in, the reward model's training steps (often; throttle).
  virtual void on_learner_progress(const LearnerProgress&) {}
  virtual void on_step(int64_t /*step*/, const rl::SacUpdateStats* /*update, null when none*/) {}
  virtual void on_transition(const TransitionRecord&) {}
  // True: every TransitionRecord carries the training task's state before the step (a save_state() per step,
  // a few microseconds; for bags from which a human teacher can later be shown the segments).
  virtual bool wants_sim_states() const { return false; }
  // After a whole step (`steps_done` = step_count()): the one point where the state is complete, so
  // checkpoints are taken here.
  virtual void on_step_end(int64_t /*steps_done*/) {}
};

// The frames of a pixel run of `config` (size, action repeat, stack, camera: config.pixels; an empty camera
// means the task's pixel_camera).
PixelOptions pixel_options(const ExperimentConfig& config);

// What an Experiment runs on instead of its in-process parts (the ROS agent node passes remote ones).
struct ExperimentParts {
  std::unique_ptr<Task> task;       // training episodes; default make_task(config.task)
  // Evaluation episodes (may serve the same simulator); default: the training task, between its episodes.
  std::unique_ptr<Task> eval_task;
  // pebble / surf: the reward learner; default PreferenceLearner(config, ..., learner_stream_seed(config.seed)).
  std::unique_ptr<RewardLearning> learner;
  // observation = pixels: the frames' source (made with pixel_options(config)); default a PixelTask rendering
  // `task` (or make_task(config.task)) here. The ROS agent passes sim_node's frames. Pixel runs take no
  // eval_task (they evaluate on this environment between training episodes) and no learner.
  std::unique_ptr<PixelEnv> pixel_env;
};

class Experiment {
 public:
  explicit Experiment(const ExperimentConfig& config, ExperimentParts parts = {});
  ~Experiment();

  const ExperimentConfig& config() const { return config_; }
  const TaskSpec& task_spec() const;
  // observation = pixels: DrQ-v2 from rendered frames (docs/pixels.md) instead of SAC on states.
  bool pixels() const { return pixel_ != nullptr; }
  // A pixel run's environment (its frame() is the latest frame, stack() the observation); null in a state run.
  const PixelEnv* pixel_env() const;
  int64_t step_count() const { return step_; }
  bool finished() const { return step_ >= config_.steps; }
  Phase phase() const;
  int total_feedback() const { return learner_ ? learner_->total_feedback() : pixel_feedback(); }
  int labelled_feedback() const { return learner_ ? learner_->labelled_feedback() : pixel_feedback(true); }
  // A pixel PEBBLE / SURF run: who answers its queries (default the perfect teacher; docs/pixels.md). Throws
  // std::logic_error in any other run.
  void set_pixel_labeller(PixelLabeller labeller);
  int pixel_rounds() const;  // sessions a pixel PEBBLE / SURF run has held (0 in any other run)
  // Whether the next due DrQ-v2 update samples QPA's hybrid minibatch (qpa.hybrid_replay from pixels).
  bool pixel_hybrid_replay_due() const;
  double wall_seconds() const;
  const TimeSplit& time_split() const { return time_; }
  // The true returns of the last 10 training episodes (a scripted teacher's skip / equal thresholds).
  const std::deque<double>& recent_true_returns() const { return recent_true_returns_; }
  // Step of the next feedback round, or -1 when no more will happen.
  int64_t next_feedback_step() const;

  // One iteration of spec §1: episode bookkeeping (and evaluation when due), action, learning, env step.
  void step(ExperimentObserver* observer = nullptr);
  // Steps until finished(), then finish().
  void run(ExperimentObserver* observer = nullptr);
  // After the last step: reports the episode that ended with it and evaluates the final policy when the
  // last step is an evaluation step (the reference stops without that last evaluation).
  void finish(ExperimentObserver* observer = nullptr);
  // `eval_episodes` deterministic episodes (action = tanh(mean)) on the evaluation task (default: the training
  // task, so only between training episodes: the loop calls it at episode boundaries and at the end).
  EvaluationSummary evaluate();

  // The complete state of the run under `folder` (docs/loop.md, "Resuming"): agent.ckpt, replay.ckpt, the
  // learner's files (reward.ckpt, ...) and experiment.ckpt (counters, RNG, current observation and episode,
  // training task state, state-entropy statistics, `note`), written last. Everything goes into
  // `folder`.tmp first, which then replaces `folder`, so a kill while saving leaves the previous checkpoint
  // (as `folder` or, between the two renames, `folder`.old) usable. Call it between steps (on_step_end).
  void save_checkpoint(const std::string& folder) const { save_checkpoint(folder, ""); }
  void save_checkpoint(const std::string& folder, const std::string& note) const;
  // Continues from a checkpoint of a run of the same configuration, on an Experiment just constructed from
  // it (no step taken). Throws std::runtime_error naming the problem when the checkpoint is missing,
  // corrupt, incomplete or of another configuration; the Experiment must not be used after a failed load.
  void load_checkpoint(const std::string& folder);
  // The `note` saved with the checkpoint load_checkpoint() read (e.g. RunRecorder's CSV sizes).
  const std::string& checkpoint_note() const { return loaded_note_; }
  // The folder a checkpoint saved to `folder` is in now: `folder`, or `folder`.old when a save was killed
  // between its renames; throws if neither holds a complete checkpoint.
  static std::string checkpoint_location(const std::string& folder);
  // Where a finished or stopped run keeps its preference learner's state (labelled_pairs.ckpt, episodes.ckpt,
  // ...): the checkpoint of an in-process run, or <run>/reward_node/ of a graph run (reward_node saves there
  // after every round, agent_node's checkpoint has none). "" when neither has a labelled_pairs.ckpt (a sac run,
  // or no round completed yet); throws like checkpoint_location when the run folder has no checkpoint at all.
  static std::string learner_state_location(const std::string& run_folder);
  // Files of the caller's in every checkpoint: `write` is called with the folder being saved, before the
  // manifest lists its files, so they are swapped in with the rest and their sizes checked on load (agent_node
  // saves a pixel run's PixelQueryStates this way).
  void set_checkpoint_extra(std::function<void(const std::string& folder)> write) {
    checkpoint_extra_ = std::move(write);
  }

  // The sampling and critic reward of a training update at this step (QPA's hybrid replay while feedback
  // remains, never in the updates after the critic reset; RUNE's beta_t); plain SAC with the options off.
  rl::SacUpdateOptions update_options(bool after_reset) const;

  // The SAC agent of a state run (throws std::logic_error in a pixel run: pixel_agent()).
  rl::Sac& agent();
  rl::DrqV2Agent& pixel_agent();  // throws std::logic_error in a state run
  RewardLearning* learner() { return learner_.get(); }
  // The learner when it runs in this process (the default), else null.
  PreferenceLearner* in_process_learner() { return dynamic_cast<PreferenceLearner*>(learner_.get()); }
  const rl::ReplayBuffer& replay() const;  // a state run's (throws std::logic_error in a pixel run)
  // PPE's EXT behaviour policy (null without ppe.ext).
  const ProximalBehaviour* behaviour() const { return behaviour_.get(); }
  // The next collected action is EXT's: its net is trained, and the budget is not spent unless
  // ppe.ext_after_budget (pre-training's uniform actions come first regardless).
  bool collects_with_ext() const;

 private:
  void begin_episode(ExperimentObserver* observer);
  void learning_block(ExperimentObserver* observer);
  // The pixel run's step (experiment_pixels.cpp) and one deterministic evaluation episode of either kind.
  void pixel_step(ExperimentObserver* observer);
  double evaluation_episode(uint64_t seed, bool& success);
  double pixel_evaluation_episode(uint64_t seed);
  Task& train_task();
  // Queries asked (or, `labelled`, answered with a label) in a pixel PEBBLE / SURF run, else 0.
  int pixel_feedback(bool labelled = false) const;
  // One feedback round of the schedule's size at this step, reported to the observer.
  void feedback_round(ExperimentObserver* observer, int queries);
  bool uses_preferences() const { return learner_ != nullptr; }
  // EXT takes a copy of the learner's Morse network whenever a new model is installed.
  void refresh_behaviour();

  ExperimentConfig config_;
  FeedbackSchedule schedule_;
  Rng rng_;
  std::unique_ptr<Task> task_, eval_task_;  // eval_task_ null: evaluate on task_
  Task& eval_task() { return eval_task_ ? *eval_task_ : *task_; }
  std::unique_ptr<rl::Sac> agent_;
  std::unique_ptr<rl::ReplayBuffer> replay_;
  std::unique_ptr<RewardLearning> learner_;
  std::unique_ptr<ProximalBehaviour> behaviour_;
  std::unique_ptr<PixelRun> pixel_;  // pixel runs: task, DrQ-v2, frame replay (task_, agent_, replay_ null)
  rl::IntrinsicReward intrinsic_;
  struct EntropyState;
  std::unique_ptr<EntropyState> entropy_;

  int64_t step_ = 0, interact_count_ = 0;
  int episode_ = 0, eval_round_ = 0;
  bool done_ = true;
  Eigen::VectorXf obs_;
  EpisodeSummary current_;
  std::deque<double> recent_true_returns_;  // maxlen 10; a 0 is pushed at the very first reset (reference)
  double start_time_ = 0.0;
  TimeSplit time_;
  std::string loaded_note_;
  std::function<void(const std::string&)> checkpoint_extra_;
};

}  // namespace surf
