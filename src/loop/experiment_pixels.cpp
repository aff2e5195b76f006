// The pixel run's step and evaluation episode (observation = pixels; docs/pixels.md), DrQ-v2's train.py order:
// act on the current stack, update (every update_every agent steps from seed_steps on), then the agent step
// (action_repeat control steps and a render). Steps count agent steps; frames = action_repeat x steps.
#include <chrono>

#include "loop/pixel_run.h"
#include "surf/common/check.h"
#include "surf/loop/experiment.h"

namespace surf {
namespace {

constexpr int kPixelUpdatesAfterReset = 100;  // S reset_update

double seconds_now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace

int Experiment::pixel_feedback(bool labelled) const {
  if (!pixel_ || !pixel_->learns_reward()) return 0;
  return labelled ? pixel_->labelled_feedback() : pixel_->total_feedback();
}

int Experiment::pixel_rounds() const { return pixel_ && pixel_->learns_reward() ? pixel_->rounds() : 0; }

bool Experiment::pixel_hybrid_replay_due() const { return pixel_ && pixel_->hybrid_replay_due(); }

void Experiment::set_pixel_labeller(PixelLabeller labeller) {
  if (!pixel_ || !pixel_->learns_reward())
    throw std::logic_error("experiment: only a pixel pebble / surf run takes a pixel labeller");
  pixel_->set_labeller(std::move(labeller));
}

const TaskSpec& Experiment::task_spec() const { return pixel_ ? pixel_->env().task().spec() : task_->spec(); }

Task& Experiment::train_task() { return pixel_ ? pixel_->env().task() : *task_; }

rl::Sac& Experiment::agent() {
  if (!agent_) throw std::logic_error("experiment: a pixel run has no SAC agent (pixel_agent())");
  return *agent_;
}

rl::DrqV2Agent& Experiment::pixel_agent() {
  if (!pixel_) throw std::logic_error("experiment: a state run has no DrQ-v2 agent (agent())");
  return pixel_->agent();
}

const rl::ReplayBuffer& Experiment::replay() const {
  if (!replay_) throw std::logic_error("experiment: a pixel run has a frame replay, not a state replay");
  return *replay_;
}

void Experiment::pixel_step(ExperimentObserver* observer) {
  if (done_) begin_episode(observer);
  PixelRun& run = *pixel_;
  const double t0 = seconds_now();
  // Uniform actions before seed_steps (num_expl_steps), then mu + sigma(step) noise, from the agent's own RNG.
  const Eigen::VectorXf action = run.agent().act(run.env().stack().data(), step_, /*eval=*/false);
  rl::DrqV2UpdateStats update;
  bool updated = false;
  double round_seconds = 0.0;
  if (run.learns_reward()) {  // PEBBLE / SURF from pixels: the state loop's schedule (spec/pixels.md §4)
    const int64_t first = schedule_.first_step();
    const int queries = schedule_.queries(step_, run.total_feedback());
    auto round = [&] {
      double training_seconds = 0.0;
      const FeedbackRoundStats r = run.feedback_round(
          queries, training_seconds, {recent_true_returns_.begin(), recent_true_returns_.end()});
      round_seconds += r.seconds;
      if (!observer) return;
      LearnerProgress trained;  // one report at the end of training, so the run's time split has it
      trained.round = r.round;
      trained.stage = LearnerStage::kTraining;
      trained.steps_done = trained.steps_planned = r.update.steps;
      trained.accuracy = r.update.accuracy;
      trained.stage_seconds = training_seconds;
      observer->on_learner_progress(trained);
      observer->on_feedback_round(step_, r);
    };
    if (step_ == first) {
      if (queries > 0) round();
      run.agent().reset_critic();  // SURF-pixel: once, after the first session
      run.updates_after_reset(step_, kPixelUpdatesAfterReset, update);
      updated = true;
      interact_count_ = 0;
    } else if (step_ > first) {
      if (queries > 0 && interact_count_ == schedule_.interval()) {
        round();
        interact_count_ = 0;
      }
      updated = run.update(step_, update);
    }
  } else {
    updated = run.update(step_, update);
  }
  time_.feedback_rounds += round_seconds;
  const double t1 = seconds_now() - round_seconds;
  SimState state_before;
  const bool with_state = observer && observer->wants_sim_states();
  if (with_state) state_before = run.env().task().save_state();
  const double t2 = seconds_now();
  float model_reward = 0.0f;
  const PixelStep result = run.step(action, model_reward);
  time_.agent_updates += t1 - t0;
  time_.simulation += seconds_now() - t2;
  if (observer) {
    rl::SacUpdateStats stats;  // the recorder's columns: DrQ-v2 has no temperature (alpha stays 0)
    stats.critic_loss = update.critic_loss;
    stats.actor_loss = update.actor_loss;
    stats.mean_q = update.mean_target;
    stats.actor_updated = stats.target_updated = updated;
    observer->on_step(step_, updated ? &stats : nullptr);
  }
  const Eigen::VectorXf next_obs = run.env().state().cast<float>();
  done_ = result.done();
  if (observer) {
    TransitionRecord t;  // obs / next_obs: the true states (the agent saw the frame stack)
    t.step = step_;
    t.episode = current_.episode;
    t.episode_step = result.agent_step - 1;
    t.obs = &obs_;
    t.action = &action;
    t.next_obs = &next_obs;
    t.true_reward = result.reward;
    t.model_reward = model_reward;
    t.time_limit = result.time_limit;
    t.done = done_;
    t.state_before = with_state ? &state_before : nullptr;
    observer->on_transition(t);
  }
  current_.true_return += result.reward;
  current_.model_return += model_reward;
  current_.diverged |= result.diverged;
  obs_ = next_obs;
  ++step_;
  ++interact_count_;
  if (observer) observer->on_step_end(step_);
}

double Experiment::pixel_evaluation_episode(uint64_t seed) {
  PixelEnv& env = pixel_->env();
  env.reset(seed);
  double total = 0.0;
  while (true) {
    const PixelStep r = env.step(pixel_->agent().act(env.stack().data(), step_, /*eval=*/true).cast<double>());
    total += r.reward;
    if (r.done()) return total;
  }
}

}  // namespace surf
