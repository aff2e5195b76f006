#include "surf/loop/experiment.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>

#include "loop/experiment_state.h"
#include "loop/pixel_run.h"
#include "surf/common/check.h"
#include "surf/loop/algorithm_configs.h"
#include "surf/loop/proximal_behaviour.h"

namespace surf {
namespace {

double now_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// Episode seeds: a deterministic function of the run seed, the stream (0 train, 1 eval) and a counter.
uint64_t episode_seed(uint64_t seed, uint64_t stream, uint64_t index) {
  uint64_t x = seed * 0x9E3779B97F4A7C15ull + stream * 0xBF58476D1CE4E5B9ull + index;
  x ^= x >> 31;
  x *= 0x94D049BB133111EBull;
  return x ^ (x >> 29);
}

constexpr int kUpdatesAfterReset = 100;  // PEBBLE's reset_update

}  // namespace

const char* to_string(Phase phase) {
  switch (phase) {
    case Phase::kSeed: return "seed";
    case Phase::kPretrain: return "pretrain";
    case Phase::kTrain: return "train";
  }
  return "?";
}

Experiment::Experiment(const ExperimentConfig& config, ExperimentParts parts)
    : config_(config), schedule_(config), rng_(config.seed), entropy_(std::make_unique<EntropyState>()) {
  config_.validate();
  if (config_.pixels_run()) {  // DrQ-v2 from pixels, evaluated on its training environment between episodes
    require(!parts.eval_task && !parts.learner,
            "experiment: observation = pixels evaluates on its training environment and learns its reward in this "
            "process (no eval_task, no learner part)");
    require(!(parts.task && parts.pixel_env), "experiment: a pixel run takes a task or a pixel_env part, not both");
    std::unique_ptr<PixelEnv> env = std::move(parts.pixel_env);
    if (!env) env = std::make_unique<PixelTask>(parts.task ? std::move(parts.task) : make_task(config_.task),
                                                pixel_options(config_));
    require(env->task().spec().name == config_.task,
            str("experiment: the task object serves ", env->task().spec().name, ", the config says ", config_.task));
    const uint64_t agent_seed = rng_.split(), sample_seed = rng_.split();
    pixel_ = std::make_unique<PixelRun>(config_, std::move(env), agent_seed, sample_seed);
    if (config_.method != "sac") {  // pebble, surf or qpa (PEBBLE-pixel with QPA's options); validated
      const uint64_t model_seed = rng_.split(), query_seed = rng_.split();
      pixel_->enable_preferences(config_, model_seed, query_seed);
    }
    start_time_ = now_seconds();
    return;
  }
  require(!parts.pixel_env, "experiment: a pixel_env part needs observation = pixels");
  task_ = parts.task ? std::move(parts.task) : make_task(config_.task);
  // Evaluation episodes run on the training environment between training episodes, as the reference's
  // evaluate() does (self.env): tasks whose reset keeps something of the previous episode (Meta-world's previous
  // frame) then see the same history in process, through the graph (one simulator) and after a resume.
  eval_task_ = std::move(parts.eval_task);
  const auto& spec = task_->spec();
  require(spec.name == config_.task && eval_task().spec().name == config_.task,
          str("experiment: the task objects serve ", spec.name, " / ", eval_task().spec().name, ", the config says ",
              config_.task));
  agent_ = std::make_unique<rl::Sac>(sac_config(config_, spec.obs_dim, spec.action_dim), rng_.split());
  replay_ = std::make_unique<rl::ReplayBuffer>(spec.obs_dim, spec.action_dim, config_.steps, config_.rune.bonus);
  require(config_.method != "sac" || !parts.learner, "experiment: method sac takes no reward learner");
  if (config_.method != "sac") {
    const uint64_t learner_seed = rng_.split();  // == learner_stream_seed(config.seed)
    learner_ = parts.learner ? std::move(parts.learner)
                             : std::make_unique<PreferenceLearner>(config_, spec.obs_dim, spec.action_dim,
                                                                   spec.episode_length, learner_seed);
    if (config_.schedule.unsup_steps > 0) {
      rl::StateEntropyConfig entropy;
      entropy.k = config_.reward.entropy_k;
      entropy.mean_update =
          config_.reward.entropy_std_quirk ? rl::RunningMeanUpdate::kReference : rl::RunningMeanUpdate::kCorrected;
      entropy_->reward = std::make_unique<rl::StateEntropyReward>(entropy);
      intrinsic_ = [this](const nn::Matrix& obs, nn::Matrix& reward) {
        entropy_->reward->compute(obs, replay_->observations(), reward);
      };
    }
    if (config_.ppe.ext) {
      require(learner_->coverage_model() != nullptr,
              "experiment: ppe.ext needs the reward learner's Morse network, and this learner provides none "
              "(in the ROS graph the agent's RemoteLearner takes it from reward_node's CoverageModel topic)");
      behaviour_ = std::make_unique<ProximalBehaviour>(config_);
    }
  }
  start_time_ = now_seconds();
}

Experiment::~Experiment() = default;

const PixelEnv* Experiment::pixel_env() const { return pixel_ ? &pixel_->env() : nullptr; }

double Experiment::wall_seconds() const { return now_seconds() - start_time_; }

Phase Experiment::phase() const {
  if (step_ < config_.schedule.seed_steps) return Phase::kSeed;
  if (uses_preferences() && step_ < config_.schedule.seed_steps + config_.schedule.unsup_steps) return Phase::kPretrain;
  return Phase::kTrain;
}

int64_t Experiment::next_feedback_step() const {
  if (!uses_preferences() || schedule_.queries(step_, learner_->total_feedback()) == 0) return -1;
  const int64_t first = schedule_.first_step();
  if (step_ <= first && learner_->rounds() == 0) return first;
  const int64_t next = step_ + (schedule_.interval() - interact_count_);
  return next < config_.steps ? next : -1;
}

void Experiment::begin_episode(ExperimentObserver* observer) {
  if (step_ > 0) {
    current_.step = step_;
    if (observer) observer->on_episode(current_);
    if (step_ % config_.schedule.eval_every == 0) {
      const EvaluationSummary summary = evaluate();
      if (observer) observer->on_evaluation(summary);
    }
  }
  const uint64_t seed = episode_seed(config_.seed, 0, static_cast<uint64_t>(episode_));
  if (pixel_) {
    pixel_->begin_episode(seed);
    obs_ = pixel_->env().state().cast<float>();  // the true state, for observers (the agent sees the stack)
  } else {
    obs_ = task_->reset(seed).cast<float>();
  }
  // The reference pushes the finished episode's true return at every reset, a 0 at the very first one.
  recent_true_returns_.push_back(step_ > 0 ? current_.true_return : 0.0);
  if (recent_true_returns_.size() > 10) recent_true_returns_.pop_front();
  current_ = EpisodeSummary();
  current_.episode = episode_++;
  done_ = false;
}

void Experiment::feedback_round(ExperimentObserver* observer, int queries) {
  PreferenceLearner* in_process = in_process_learner();
  if (observer) {
    learner_->set_progress_sink([observer](const LearnerProgress& p) { observer->on_learner_progress(p); });
    if (in_process)
      in_process->set_answers_sink(
          [observer, this](const RoundAnswers& a) { observer->on_feedback_answers(step_, a); });
  }
  const double start = now_seconds();
  const FeedbackRoundStats round = learner_->feedback_round(queries, recent_true_returns_);
  time_.feedback_rounds += now_seconds() - start;
  learner_->set_progress_sink(nullptr);
  if (in_process) in_process->set_answers_sink(nullptr);
  refresh_behaviour();
  if (observer) observer->on_feedback_round(step_, round);
}

void Experiment::refresh_behaviour() {
  if (behaviour_) behaviour_->refresh(*learner_->coverage_model());
}

bool Experiment::collects_with_ext() const {
  if (!behaviour_ || !behaviour_->active()) return false;
  return config_.ppe.ext_after_budget || learner_->total_feedback() < config_.feedback.budget;
}

rl::SacUpdateOptions Experiment::update_options(bool after_reset) const {
  rl::SacUpdateOptions options;
  if (!uses_preferences()) return options;  // sac: the true reward, uniform replay
  // RUNE: beta_t at the global environment step, also in the updates after the critic reset.
  if (config_.rune.bonus) options.bonus_weight = static_cast<float>(config_.rune.beta(step_));
  // QPA's hybrid replay while feedback remains to be asked; the updates after the reset sample uniformly.
  if (config_.qpa.hybrid_replay && !after_reset && learner_->total_feedback() < config_.feedback.budget) {
    const int64_t complete = episode_ - (done_ ? 0 : 1);  // training episodes that have ended
    const int64_t n = std::min<int64_t>(config_.feedback.pool, complete);
    options.recent_steps = std::min<int64_t>(n * task_->spec().episode_length, replay_->size());
    options.omega = config_.qpa.omega;
  }
  return options;
}

void Experiment::learning_block(ExperimentObserver* observer) {
  const rl::SacUpdateStats* reported = nullptr;
  rl::SacUpdateStats stats;
  const int64_t seed_steps = config_.schedule.seed_steps;
  if (!uses_preferences()) {
    if (step_ >= seed_steps) {  // plain SAC (train_SAC.py): update from the end of the seed steps
      stats = agent_->update(*replay_, step_);
      reported = &stats;
    }
    if (observer) observer->on_step(step_, reported);
    return;
  }
  const int64_t first_round_step = schedule_.first_step();
  if (learner_->take_new_model()) {  // an asynchronous round has finished
    learner_->relabel(*replay_);
    refresh_behaviour();
  }
  const int queries = schedule_.queries(step_, learner_->total_feedback());
  if (step_ == first_round_step) {
    if (queries > 0) feedback_round(observer, queries);
    learner_->relabel(*replay_);
    agent_->reset_critic();
    const rl::SacUpdateOptions after_reset = update_options(/*after_reset=*/true);
    for (int i = 0; i < kUpdatesAfterReset; ++i) stats = agent_->update(*replay_, i, after_reset);
    interact_count_ = 0;
    reported = &stats;
  } else if (step_ > first_round_step) {
    if (queries > 0 && interact_count_ == schedule_.interval()) {
      feedback_round(observer, queries);
      learner_->relabel(*replay_);
      interact_count_ = 0;
    }
    stats = agent_->update(*replay_, step_, update_options(/*after_reset=*/false));
    reported = &stats;
  } else if (step_ > seed_steps) {
    stats = agent_->update(*replay_, step_, intrinsic_ ? &intrinsic_ : nullptr);
    reported = &stats;
  }
  if (observer) observer->on_step(step_, reported);
}

void Experiment::step(ExperimentObserver* observer) {
  require(!finished(), "experiment: already finished");
  if (pixel_) return pixel_step(observer);
  if (done_) begin_episode(observer);
  const auto& spec = task_->spec();

  Eigen::VectorXf action(spec.action_dim);
  if (step_ < config_.schedule.seed_steps) {
    for (int i = 0; i < spec.action_dim; ++i) action[i] = static_cast<float>(rng_.uniform(-1.0, 1.0));
  } else if (collects_with_ext()) {
    action = behaviour_->act(*agent_, obs_);  // PPE's EXT: from the first Morse fit on, never in evaluation
  } else {
    action = agent_->act(obs_, /*sample=*/true);
  }

  // The step is started before the learning block and collected after it: a remote simulator computes it
  // while the agent updates (same results: the update does not use the step, and in-process tasks step in
  // finish_step()).
  SimState state_before;
  const bool with_state = observer && observer->wants_sim_states();
  if (with_state) state_before = task_->save_state();
  const double t0 = now_seconds();
  task_->start_step(action.cast<double>());
  const double t1 = now_seconds(), rounds_before = time_.feedback_rounds;
  learning_block(observer);
  const double t2 = now_seconds();
  const StepResult result = task_->finish_step();
  time_.simulation += (t1 - t0) + (now_seconds() - t2);
  time_.agent_updates += (t2 - t1) - (time_.feedback_rounds - rounds_before);
  const Eigen::VectorXf next_obs = result.observation.cast<float>();
  const float true_reward = static_cast<float>(result.reward);
  float bonus = 0.0f;  // RUNE's r_int, stored beside r_hat
  const float reward = !learner_            ? true_reward
                       : config_.rune.bonus ? learner_->predict_with_bonus(obs_, action, bonus)
                                            : learner_->predict(obs_, action);
  done_ = result.done();
  // DMC tasks end only at the time limit (or a divergence, which is no true terminal): always bootstrap.
  replay_->add(obs_, action, reward, next_obs, done_, /*done_no_max=*/false, bonus);
  if (learner_) learner_->add_step(obs_, action, true_reward, done_);
  if (observer) {
    TransitionRecord t;
    t.step = step_;
    t.episode = current_.episode;
    t.episode_step = result.episode_step - 1;
    t.obs = &obs_;
    t.action = &action;
    t.next_obs = &next_obs;
    t.true_reward = result.reward;
    t.model_reward = reward;
    t.success = result.success;
    t.time_limit = result.time_limit;
    t.done = done_;
    t.state_before = with_state ? &state_before : nullptr;
    observer->on_transition(t);
  }

  current_.true_return += result.reward;
  current_.model_return += reward;
  current_.success |= result.success;
  current_.diverged |= result.diverged;
  obs_ = next_obs;
  ++step_;
  ++interact_count_;
  if (observer) observer->on_step_end(step_);
}

void Experiment::run(ExperimentObserver* observer) {
  while (!finished()) step(observer);
  finish(observer);
}

void Experiment::finish(ExperimentObserver* observer) {
  current_.step = step_;
  if (observer && done_) observer->on_episode(current_);  // the episode that ended at the last step
  if (step_ % config_.schedule.eval_every == 0) {
    const EvaluationSummary summary = evaluate();
    if (observer) observer->on_evaluation(summary);
  }
}

EvaluationSummary Experiment::evaluate() {
  const double start = now_seconds();
  EvaluationSummary s;
  s.step = step_;
  int successes = 0;
  for (int e = 0; e < config_.schedule.eval_episodes; ++e) {
    const uint64_t index = static_cast<uint64_t>(eval_round_) * config_.schedule.eval_episodes + e;
    bool success = false;
    s.returns.push_back(evaluation_episode(episode_seed(config_.seed, 1, index), success));
    successes += success ? 1 : 0;
  }
  ++eval_round_;
  const double n = static_cast<double>(s.returns.size());
  for (double r : s.returns) s.mean_return += r / n;
  for (double r : s.returns) s.std_return += (r - s.mean_return) * (r - s.mean_return) / n;
  s.std_return = std::sqrt(s.std_return);
  s.success_rate = 100.0 * successes / n;
  s.total_feedback = total_feedback();
  s.labelled_feedback = labelled_feedback();
  s.wall_seconds = wall_seconds();
  time_.evaluation += now_seconds() - start;
  return s;
}

double Experiment::evaluation_episode(uint64_t seed, bool& success) {
  if (pixel_) return pixel_evaluation_episode(seed);
  Eigen::VectorXf obs = eval_task().reset(seed).cast<float>();
  double total = 0.0;
  while (true) {
    const StepResult r = eval_task().step(agent_->act(obs, /*sample=*/false).cast<double>());
    total += r.reward;
    success |= r.success;
    obs = r.observation.cast<float>();
    if (r.done()) return total;
  }
}

}  // namespace surf
