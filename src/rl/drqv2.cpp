#include "surf/rl/drqv2.h"

#include <algorithm>
#include <chrono>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "surf/common/check.h"
#include "surf/nn/adam.h"
#include "surf/nn/random_shift.h"
#include "surf/nn/serialize.h"

namespace surf::rl {

namespace {

constexpr uint32_t kDrqV2FileVersion = 1;

double elapsed_ms(std::chrono::steady_clock::time_point& clock) {
  const auto now = std::chrono::steady_clock::now();
  const double ms = std::chrono::duration<double, std::milli>(now - clock).count();
  clock = now;
  return ms;
}

void fill_normal(Matrix& m, int64_t rows, int64_t cols, Rng& rng) {
  m.resize(rows, cols);
  for (int64_t i = 0; i < m.size(); ++i) m.data()[i] = static_cast<float>(rng.normal());
}

nn::AdamConfig adam(float lr) {
  nn::AdamConfig c;
  c.lr = lr;
  return c;
}

}  // namespace

void DrqV2Config::validate() const {
  encoder.validate();
  require(action_dim >= 1, str("DrqV2Config: action_dim must be >= 1, got ", action_dim));
  require(feature_dim >= 1, str("DrqV2Config: feature_dim must be >= 1, got ", feature_dim));
  require(hidden >= 1, str("DrqV2Config: hidden must be >= 1, got ", hidden));
  require(lr > 0.0f, str("DrqV2Config: lr must be > 0, got ", lr));
  require(tau > 0.0f && tau <= 1.0f, str("DrqV2Config: tau must be in (0, 1], got ", tau));
  require(std_init >= 0.0 && std_final >= 0.0,
          str("DrqV2Config: std_init / std_final must be >= 0, got ", std_init, " / ", std_final));
  require(std_duration >= 1, str("DrqV2Config: std_duration must be >= 1, got ", std_duration));
  require(stddev_clip > 0.0f, str("DrqV2Config: stddev_clip must be > 0, got ", stddev_clip));
  require(num_expl_steps >= 0, str("DrqV2Config: num_expl_steps must be >= 0, got ", num_expl_steps));
  require(update_every >= 1, str("DrqV2Config: update_every must be >= 1, got ", update_every));
  require(shift_pad >= 0, str("DrqV2Config: shift_pad must be >= 0, got ", shift_pad));
  require(batch >= 1, str("DrqV2Config: batch must be >= 1, got ", batch));
  require(n_step >= 1, str("DrqV2Config: n_step must be >= 1, got ", n_step));
  require(gamma >= 0.0 && gamma <= 1.0, str("DrqV2Config: gamma must be in [0, 1], got ", gamma));
  // bf16 (convolutions and matrix products on bf16 inputs, fp32 accumulation, parameters and optimiser state in
  // fp32) needs AVX512-BF16; resolve() names the missing instructions.
  nn::resolve(precision);
}

DrqNetShape DrqV2Config::net_shape() const {
  DrqNetShape s;
  s.input_dim = static_cast<int>(encoder.output_dim());
  s.feature_dim = feature_dim;
  s.hidden = hidden;
  s.action_dim = action_dim;
  s.hidden_activation = hidden_activation;
  return s;
}

FrameReplayConfig DrqV2Config::replay_config(int frame_stack, int64_t capacity) const {
  require(frame_stack >= 1 && encoder.channels % frame_stack == 0,
          str("DrqV2Config replay_config: encoder channels ", encoder.channels,
              " are not a whole number of stacks of ", frame_stack, " frames"));
  FrameReplayConfig r;
  r.channels = encoder.channels / frame_stack;
  r.height = encoder.height;
  r.width = encoder.width;
  r.action_dim = action_dim;
  r.frame_stack = frame_stack;
  r.n_step = n_step;
  r.gamma = gamma;
  r.capacity = capacity;
  return r;
}

double drqv2_stddev(const DrqV2Config& config, int64_t step) {
  const double mix = std::clamp(static_cast<double>(step) / static_cast<double>(config.std_duration), 0.0, 1.0);
  return config.std_init + (config.std_final - config.std_init) * mix;
}

struct DrqV2Agent::Impl {
  DrqV2Config config;
  Rng rng;
  nn::DrqEncoder encoder;
  DrqActor actor;
  DrqCritic critic;
  DrqCritic target;
  nn::Adam encoder_opt, actor_opt, critic_opt;
  int64_t updates = 0;
  std::vector<uint8_t> obs_aug, next_aug;
  Matrix next_features, y, grad_features, noise, mu;

  Impl(const DrqV2Config& c, uint64_t seed)
      : config((c.validate(), c)),
        rng(seed),
        encoder(c.encoder, rng, c.precision),
        actor(c.net_shape(), rng, c.precision),
        critic(c.net_shape(), rng, c.precision),
        target(critic),
        encoder_opt(encoder.parameters(), adam(c.lr)),
        actor_opt(actor.parameters(), adam(c.lr)),
        critic_opt(critic.parameters(), adam(c.lr)) {}
};

DrqV2Agent::DrqV2Agent(const DrqV2Config& config, uint64_t seed) : impl_(std::make_unique<Impl>(config, seed)) {}

void DrqV2Agent::reset_critic() {
  Impl& im = *impl_;
  const DrqCritic fresh(im.config.net_shape(), im.rng, im.config.precision);
  im.critic.copy_from(fresh);  // in place: the critic Adam's parameter pointers stay valid
  im.critic.zero_grad();
  im.target.copy_from(im.critic);
  im.critic_opt = nn::Adam(im.critic.parameters(), adam(im.config.lr));
}
DrqV2Agent::~DrqV2Agent() = default;
DrqV2Agent::DrqV2Agent(DrqV2Agent&&) noexcept = default;
DrqV2Agent& DrqV2Agent::operator=(DrqV2Agent&&) noexcept = default;

Eigen::VectorXf DrqV2Agent::act(const std::uint8_t* stack, int64_t step, bool eval) {
  require(stack != nullptr, "DrqV2Agent act: null stack");
  Impl& im = *impl_;
  const int da = im.config.action_dim;
  Eigen::VectorXf action(da);
  if (!eval && step < im.config.num_expl_steps) {
    for (int i = 0; i < da; ++i) action(i) = static_cast<float>(im.rng.uniform(-1.0, 1.0));
    return action;
  }
  im.actor.predict(im.encoder.forward(stack, 1), im.mu);
  if (eval) {
    action = im.mu.row(0).transpose();
    return action;
  }
  fill_normal(im.noise, 1, da, im.rng);
  Matrix sample;
  truncated_normal_sample(im.mu, static_cast<float>(drqv2_stddev(im.config, step)), /*clip=*/0.0f, im.noise,
                          sample);
  action = sample.row(0).transpose();
  return action;
}

DrqV2UpdateStats DrqV2Agent::update(const FrameBatch& batch, int64_t step) {
  Impl& im = *impl_;
  const DrqV2Config& c = im.config;
  DrqV2UpdateStats stats;
  if (step % c.update_every != 0) return stats;
  const int64_t n = batch.size;
  const size_t bytes = static_cast<size_t>(n) * static_cast<size_t>(c.encoder.input_size());
  require(n >= 1, "DrqV2Agent update: empty batch");
  require(batch.obs.size() == bytes && batch.next_obs.size() == bytes,
          str("DrqV2Agent update: obs / next_obs hold ", batch.obs.size(), " / ", batch.next_obs.size(),
              " bytes, expected ", bytes, " (", n, " stacks of ", c.encoder.channels, "x", c.encoder.height, "x",
              c.encoder.width, ")"));
  require(batch.action.rows() == n && batch.action.cols() == c.action_dim,
          str("DrqV2Agent update: action is ", batch.action.rows(), "x", batch.action.cols(), ", expected ", n,
              "x", c.action_dim));
  require(batch.reward.rows() == n && batch.reward.cols() == 1 && batch.discount.rows() == n &&
              batch.discount.cols() == 1,
          "DrqV2Agent update: reward and discount must be [batch, 1]");
  auto clock = std::chrono::steady_clock::now();

  // Independent shifts of obs and next_obs.
  im.obs_aug.resize(bytes);
  im.next_aug.resize(bytes);
  const nn::ShiftShape shape{n, c.encoder.channels, c.encoder.height, c.encoder.width};
  nn::random_shift(batch.obs.data(), im.obs_aug.data(), shape, c.shift_pad, im.rng);
  nn::random_shift(batch.next_obs.data(), im.next_aug.data(), shape, c.shift_pad, im.rng);
  const float sigma = static_cast<float>(drqv2_stddev(c, step));
  stats.stddev = sigma;

  // next_obs through the online encoder without gradient, first: the encoder's cache then belongs to obs.
  im.next_features = im.encoder.forward(im.next_aug.data(), n);
  fill_normal(im.noise, n, c.action_dim, im.rng);
  drqv2_critic_target(im.actor, im.target, im.next_features, batch.reward, batch.discount, sigma,
                      c.stddev_clip, im.noise, im.y);
  const Matrix& features = im.encoder.forward(im.obs_aug.data(), n);
  stats.ms_encode = elapsed_ms(clock);

  // Critic loss: steps the critic and the encoder (the encoder's only teacher).
  im.critic_opt.zero_grad();
  im.encoder_opt.zero_grad();
  const DrqCriticLoss cl = drqv2_critic_loss(im.critic, features, batch.action, im.y, true, &im.grad_features);
  im.encoder.backward(im.grad_features);
  im.critic_opt.step();
  im.encoder_opt.step();
  stats.critic_loss = cl.loss;
  stats.mean_q1 = cl.mean_q1;
  stats.mean_q2 = cl.mean_q2;
  stats.mean_target = cl.mean_target;
  stats.ms_critic = elapsed_ms(clock);

  // Actor loss on the features computed before the encoder step (DrQ-v2's obs.detach()), against the stepped
  // critic; only the actor's gradients are formed.
  fill_normal(im.noise, n, c.action_dim, im.rng);
  im.actor_opt.zero_grad();
  const DrqActorLoss al = drqv2_actor_loss(im.actor, im.critic, features, sigma, c.stddev_clip, im.noise, true);
  im.actor_opt.step();
  stats.actor_loss = al.loss;
  stats.ms_actor = elapsed_ms(clock);

  im.target.polyak_from(im.critic, c.tau);
  stats.ms_polyak = elapsed_ms(clock);
  ++im.updates;
  stats.updated = true;
  return stats;
}

const DrqV2Config& DrqV2Agent::config() const { return impl_->config; }
int64_t DrqV2Agent::updates() const { return impl_->updates; }
nn::DrqEncoder& DrqV2Agent::encoder() { return impl_->encoder; }
DrqActor& DrqV2Agent::actor() { return impl_->actor; }
DrqCritic& DrqV2Agent::critic() { return impl_->critic; }
DrqCritic& DrqV2Agent::target_critic() { return impl_->target; }

double DrqV2Agent::update_flop(int64_t batch) const {
  const DrqV2Config& c = impl_->config;
  const DrqNetShape s = c.net_shape();
  const double enc = static_cast<double>(c.encoder.macs_per_sample());
  const double conv1 = static_cast<double>(c.encoder.conv(0).macs_per_sample());
  const double trunk = static_cast<double>(s.input_dim) * s.feature_dim;
  const double actor = static_cast<double>(s.actor_macs_per_sample());
  const double critic = static_cast<double>(s.critic_macs_per_sample());
  const double policy = actor - trunk, heads = critic - trunk;
  // MACs per sample: encoder 2 forwards + backward (data and weights, conv1 weights only); target: actor +
  // target critic forwards; critic: forward + backward with input gradient (2x); actor loss: actor and critic
  // forwards, the heads' input gradient, the policy's full backward and the trunk's weight gradient.
  const double macs = 2 * enc + (2 * enc - conv1) + (actor + critic) + 3 * critic +
                      (actor + critic + heads + 2 * policy + trunk);
  return 2.0 * macs * static_cast<double>(batch);
}

void DrqV2Agent::save(const std::string& path) const {
  const Impl& im = *impl_;
  nn::BinaryWriter out;
  out.text("encoder", im.config.encoder.describe());
  out.u32("action_dim", im.config.action_dim);
  out.u32("feature_dim", im.config.feature_dim);
  out.u32("hidden", im.config.hidden);
  im.encoder.write(out);
  im.actor.write(out);
  im.critic.write(out);
  im.target.write(out);
  im.encoder_opt.write(out);
  im.actor_opt.write(out);
  im.critic_opt.write(out);
  out.i64("updates", im.updates);
  std::ostringstream rng_state;
  rng_state << impl_->rng.engine();  // the engine has no const accessor
  out.text("rng", rng_state.str());
  out.save(path, "drqv2", kDrqV2FileVersion);
}

void DrqV2Agent::load(const std::string& path) {
  nn::BinaryReader in(path, "drqv2", kDrqV2FileVersion);
  const DrqV2Config& c = impl_->config;
  const std::string encoder = in.text("encoder");
  const uint32_t action_dim = in.u32("action_dim"), feature_dim = in.u32("feature_dim"), hidden = in.u32("hidden");
  if (encoder != c.encoder.describe() || action_dim != static_cast<uint32_t>(c.action_dim) ||
      feature_dim != static_cast<uint32_t>(c.feature_dim) || hidden != static_cast<uint32_t>(c.hidden)) {
    throw std::runtime_error(str("DrQ-v2 checkpoint '", path, "': ", encoder, ", action ", action_dim,
                                 ", features ", feature_dim, ", hidden ", hidden, " does not match this agent (",
                                 c.encoder.describe(), ", action ", c.action_dim, ", features ", c.feature_dim,
                                 ", hidden ", c.hidden, ")"));
  }
  // Read into a fresh agent and swap at the end, so a bad file leaves this one unchanged.
  auto fresh = std::make_unique<Impl>(c, 0);
  fresh->encoder.read(in);
  fresh->actor.read(in);
  fresh->critic.read(in);
  fresh->target.read(in);
  fresh->encoder_opt.read(in);
  fresh->actor_opt.read(in);
  fresh->critic_opt.read(in);
  fresh->updates = in.i64("updates");
  std::istringstream rng_state(in.text("rng"));
  rng_state >> fresh->rng.engine();
  if (rng_state.fail()) throw std::runtime_error(str("DrQ-v2 checkpoint '", path, "': corrupt RNG state"));
  in.expect_end();
  impl_ = std::move(fresh);
}

}  // namespace surf::rl
