#include "loop/pixel_run.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "surf/common/check.h"
#include "surf/nn/precision.h"
#include "loop/experiment_state.h"
#include "surf/nn/serialize.h"

namespace surf {
namespace {

constexpr uint32_t kPixelStateVersion = 2;  // 2: the labelled / asked counts (skipped answers)

}  // namespace

rl::DrqV2Config drqv2_config(const ExperimentConfig& c, int action_dim) {
  const PixelSettings& p = c.pixels;
  rl::DrqV2Config d;
  d.encoder.channels = 3 * p.frame_stack;
  d.encoder.height = d.encoder.width = p.size;
  d.encoder.filters = p.filters;
  d.action_dim = action_dim;
  d.feature_dim = p.feature_dim;
  d.hidden = p.hidden;
  d.lr = static_cast<float>(p.lr);
  d.tau = static_cast<float>(p.tau);
  d.std_init = p.std_init;
  d.std_final = p.std_final;
  d.std_duration = p.std_duration;
  d.stddev_clip = static_cast<float>(p.stddev_clip);
  d.num_expl_steps = c.schedule.seed_steps;  // D: num_expl_steps 2000 = num_seed_frames / 2
  d.update_every = p.update_every;
  d.shift_pad = p.shift_pad;
  d.batch = p.batch;
  d.n_step = p.n_step;
  d.gamma = p.discount;
  // Only an explicit "bf16" puts the agent on bf16 (docs/pixels.md): "auto" stays fp32 for pixel runs, whose
  // learning in bf16 has not been measured at scale. The pixel reward model is fp32 in every case.
  d.precision = c.precision == "bf16" ? nn::Precision::kBf16 : nn::Precision::kFp32;
  d.validate();
  return d;
}

PixelOptions pixel_options(const ExperimentConfig& c) {
  PixelOptions o;
  o.size = c.pixels.size;
  o.action_repeat = c.pixels.action_repeat;
  o.frame_stack = c.pixels.frame_stack;
  o.camera = c.pixels.camera;
  return o;
}

namespace {

std::unique_ptr<PixelEnv> checked_env(std::unique_ptr<PixelEnv> env, const ExperimentConfig& config) {
  require(env != nullptr, "pixel run: no pixel environment");
  const PixelOptions o = pixel_options(config);
  require(env->size() == o.size && env->action_repeat() == o.action_repeat && env->frame_stack() == o.frame_stack,
          str("pixel run: the pixel environment has ", env->size(), "x", env->size(), " frames, action repeat ",
              env->action_repeat(), ", stack ", env->frame_stack(), "; the configuration says ", o.size, ", ",
              o.action_repeat, ", ", o.frame_stack));
  return env;
}

}  // namespace

PixelRun::PixelRun(const ExperimentConfig& config, std::unique_ptr<PixelEnv> env, uint64_t agent_seed,
                   uint64_t sample_seed)
    : seed_steps_(config.schedule.seed_steps),
      owned_env_(checked_env(std::move(env), config)),
      env_(*owned_env_),
      agent_(drqv2_config(config, env_.action_dim()), agent_seed),
      replay_(agent_.config().replay_config(config.pixels.frame_stack, config.pixels.replay_capacity)),
      sample_rng_(sample_seed) {}

void PixelRun::begin_episode(uint64_t seed) {
  env_.reset(seed);
  started_ = true;
  replay_.start_episode(env_.frame().data());
}

PixelStep PixelRun::step(const Eigen::VectorXf& action, float& model_reward) {
  if (model_) {  // r̂ on the stack the action is taken on (S: every env step, also after feedback ends)
    one_action_ = action.transpose();
    model_->predict(env_.stack().data(), one_action_, one_reward_);
  }
  const PixelStep r = env_.step(action.cast<double>());
  const float reward = static_cast<float>(r.reward);
  model_reward = model_ ? one_reward_(0, 0) : reward;
  // DMC episodes end at the time limit (discount 1, D's extended time step), or a divergence (no true terminal).
  replay_.add(env_.frame().data(), action, model_reward, reward, 1.0f);
  if (r.done()) replay_.end_episode();
  return r;
}

bool PixelRun::update(int64_t step, rl::DrqV2UpdateStats& stats) {
  const auto& c = agent_.config();
  if (step < seed_steps_ || step % c.update_every != 0) return false;
  bool sampleable = false;  // before the first episode ends (short test runs) there is nothing to sample
  for (const auto& e : replay_.episodes()) sampleable |= e.complete && e.steps() >= c.n_step;
  if (!sampleable) return false;
  if (hybrid_replay_due()) {  // QPA: floor(B (1 - omega)) uniform rows, floor(B omega) from the latest episodes
    const int uniform = static_cast<int>(std::floor(c.batch * (1.0 - omega_)));
    const int recent = static_cast<int>(std::floor(c.batch * omega_));
    replay_.sample_hybrid(uniform, recent, hybrid_episodes_, sample_rng_, batch_);
  } else {
    replay_.sample(c.batch, sample_rng_, batch_);
  }
  stats = agent_.update(batch_, step);
  return stats.updated;
}

bool PixelRun::hybrid_replay_due() const {
  return hybrid_replay_ && model_ && rounds_ > 0 && feedback_total_ < feedback_budget_;
}

void PixelRun::updates_after_reset(int64_t step, int n, rl::DrqV2UpdateStats& stats) {
  for (int i = 0; i < n; ++i) {
    replay_.sample(agent_.config().batch, sample_rng_, batch_);
    stats = agent_.update(batch_, step);
  }
}

void PixelRun::save(const std::string& prefix) const {
  agent_.save(prefix + "agent.ckpt");
  replay_.save(prefix + "replay.ckpt");
  nn::BinaryWriter out;
  out.u32("started", started_ ? 1 : 0);
  if (started_) {
    const PixelState s = env_.save_state();
    write_sim_state(out, s.sim);
    out.bytes("stack", std::string(s.stack.begin(), s.stack.end()));
    out.i64("agent_step", s.agent_step);
  }
  std::ostringstream rng;
  Rng copy = sample_rng_;
  rng << copy.engine();
  out.text("sample_rng", rng.str());
  save_preferences(out, prefix);
  out.save(prefix + "pixel.ckpt", "pixel_run", kPixelStateVersion);
}

void PixelRun::load(const std::string& prefix) {
  const std::string path = prefix + "pixel.ckpt";
  nn::BinaryReader in(path, "pixel_run", kPixelStateVersion);
  const bool started = in.u32("started") != 0;
  PixelState state;
  if (started) {
    state.sim = read_sim_state(in, path);
    const std::string stack = in.bytes("stack");
    state.stack.assign(stack.begin(), stack.end());
    state.agent_step = static_cast<int>(in.i64("agent_step"));
  }
  std::istringstream rng(in.text("sample_rng"));
  std::mt19937_64 engine;
  rng >> engine;
  if (rng.fail()) throw std::runtime_error(str("checkpoint '", path, "': unreadable RNG state"));
  load_preferences(in, prefix);
  in.expect_end();
  agent_.load(prefix + "agent.ckpt");
  replay_.load(prefix + "replay.ckpt");
  if (started) {
    try {
      env_.restore_state(state);
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(str("checkpoint '", path, "': ", e.what()));
    }
  }
  started_ = started;
  sample_rng_.engine() = engine;
}

}  // namespace surf
