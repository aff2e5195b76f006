// GCC 12 reports a false -Wmaybe-uninitialized inside Eigen's AVX-512 min/max/tanh kernels.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

#include "surf/rl/sac.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include "surf/common/check.h"
#include "surf/nn/serialize.h"
#include "surf/nn/threading.h"
#include "surf/rl/sac_losses.h"
#include "surf/rl/tanh_gaussian.h"
#include "rl/sac_overlapped_update.h"

namespace surf::rl {

using nn::Adam;
using nn::AdamConfig;
using nn::MlpSpec;

namespace {

constexpr uint32_t kSacFileVersion = 1;

MlpSpec net_spec(const SacConfig& c, int input_dim, int output_dim) {
  MlpSpec spec;
  spec.input_dim = input_dim;
  spec.hidden = c.hidden;
  spec.output_dim = output_dim;
  spec.hidden_activation = nn::Activation::kRelu;
  spec.output_activation = nn::Activation::kIdentity;
  spec.init = nn::Init::kOrthogonal;
  return spec;
}

AdamConfig adam_config(const SacConfig& c, float lr) {
  AdamConfig a;
  a.lr = lr;
  a.beta1 = c.beta1;
  a.beta2 = c.beta2;
  return a;
}

void fill_normal(Matrix& m, int64_t rows, int64_t cols, Rng& rng) {
  m.resize(rows, cols);
  for (int64_t i = 0; i < m.size(); ++i) m.data()[i] = static_cast<float>(rng.normal());
}

double elapsed_ms(std::chrono::steady_clock::time_point& since) {
  const auto now = std::chrono::steady_clock::now();
  const double ms = std::chrono::duration<double, std::milli>(now - since).count();
  since = now;
  return ms;
}

// True when a critic's largest product would run on all threads (threading.h) and there are at least two.
bool critics_side_by_side(const SacConfig& c) {
  if (!c.parallel_critics || nn::max_threads() < 2) return false;
  double largest = 0, in = c.obs_dim + c.action_dim;
  for (int width : c.hidden) {
    largest = std::max(largest, 2.0 * c.batch_size * in * width);
    in = width;
  }
  return largest >= nn::parallel_min_flops();
}

std::vector<nn::Parameter*> both(Mlp& a, Mlp& b) {
  std::vector<nn::Parameter*> all = a.parameters();
  for (nn::Parameter* p : b.parameters()) all.push_back(p);
  return all;
}

}  // namespace

struct Sac::Impl {
  SacConfig config;
  Rng rng;
  std::unique_ptr<Mlp> actor, q1, q2, target1, target2;
  nn::Parameter log_alpha{"log_alpha", 1, 1};
  std::unique_ptr<Adam> actor_optimizer, critic_optimizer, alpha_optimizer;
  int64_t updates = 0;
  // Workspaces reused by every update (no allocation once the batch size is fixed).
  Batch batch;
  Matrix noise, reward, next_output, next_obs_action, target1_q, target2_q, y, obs_action;
  TanhGaussianSample<float> next;
  SacLossWorkspace losses;
  // Set when each critic's products are big enough to run on all threads: then each critic gets one thread
  // and the two run side by side instead (see parallel_pair.h).
  std::unique_ptr<ParallelPair> pair;
  // Set when every product runs on one thread anyway: the whole update is scheduled on two threads
  // (sac_overlapped_update.h; same results as the sequential update).
  bool overlap = false;
  detail::OverlapWorkspace overlap_work;

  Impl(const SacConfig& c, uint64_t seed) : config(c), rng(seed) {
    config.validate();
    overlap = detail::overlapped_update_applies(config);
    if (overlap || critics_side_by_side(config)) pair = std::make_unique<ParallelPair>();
    actor =
        std::make_unique<Mlp>(net_spec(config, config.obs_dim, 2 * config.action_dim), rng, config.precision);
    if (overlap) actor->set_max_threads(1);  // its products are single-threaded already; keep them so
    log_alpha.mutable_value()(0, 0) = std::log(config.init_temperature);
    actor_optimizer = std::make_unique<Adam>(actor->parameters(), adam_config(config, config.actor_lr));
    alpha_optimizer =
        std::make_unique<Adam>(std::vector<nn::Parameter*>{&log_alpha}, adam_config(config, config.alpha_lr));
    new_critic();
  }

  void new_critic() {
    const MlpSpec spec = net_spec(config, config.obs_dim + config.action_dim, 1);
    q1 = std::make_unique<Mlp>(spec, rng, config.precision);
    q2 = std::make_unique<Mlp>(spec, rng, config.precision);
    if (pair) {
      q1->set_max_threads(1);
      q2->set_max_threads(1);
    }
    target1 = std::make_unique<Mlp>(*q1);
    target2 = std::make_unique<Mlp>(*q2);
    critic_optimizer = std::make_unique<Adam>(both(*q1, *q2), adam_config(config, config.critic_lr));
  }

  float alpha() const { return std::exp(log_alpha.value()(0, 0)); }
};

Sac::Sac(const SacConfig& config, uint64_t seed) : impl_(std::make_unique<Impl>(config, seed)) {}
Sac::~Sac() = default;
Sac::Sac(Sac&&) noexcept = default;
Sac& Sac::operator=(Sac&&) noexcept = default;

const SacConfig& Sac::config() const { return impl_->config; }
float Sac::alpha() const { return impl_->alpha(); }
float Sac::log_alpha() const { return impl_->log_alpha.value()(0, 0); }
int64_t Sac::updates() const { return impl_->updates; }
Mlp& Sac::actor() { return *impl_->actor; }
Mlp& Sac::critic1() { return *impl_->q1; }
Mlp& Sac::critic2() { return *impl_->q2; }
Mlp& Sac::target_critic1() { return *impl_->target1; }
Mlp& Sac::target_critic2() { return *impl_->target2; }

void Sac::reset_critic() { impl_->new_critic(); }
const Batch& Sac::last_batch() const { return impl_->batch; }

Matrix Sac::act_batch(const Matrix& obs, bool sample) {
  Impl& im = *impl_;
  require(obs.cols() == im.config.obs_dim,
          str("Sac act: observation has ", obs.cols(), " values, expected ", im.config.obs_dim));
  const Matrix output = im.actor->predict(obs);
  const int dim = im.config.action_dim;
  if (!sample) return output.leftCols(dim).array().tanh().matrix();
  fill_normal(im.noise, obs.rows(), dim, im.rng);
  TanhGaussianSample<float> s;
  tanh_gaussian_sample<float>(output, im.noise, im.config.log_std_min, im.config.log_std_max, s);
  return s.action.cwiseMax(-1.0f).cwiseMin(1.0f);
}

Eigen::VectorXf Sac::act(const Eigen::VectorXf& obs, bool sample) {
  Matrix row = obs.transpose();
  return act_batch(row, sample).row(0).transpose();
}

SacUpdateStats Sac::update(const ReplayBuffer& buffer, int64_t step, const IntrinsicReward* intrinsic) {
  SacUpdateOptions options;
  options.intrinsic = intrinsic;
  return update(buffer, step, options);
}

SacUpdateStats Sac::update(const ReplayBuffer& buffer, int64_t step, const SacUpdateOptions& options) {
  Impl& im = *impl_;
  require(buffer.obs_dim() == im.config.obs_dim && buffer.action_dim() == im.config.action_dim,
          "Sac update: replay buffer dims do not match the agent");
  if (options.recent_steps > 0) {
    require(options.omega > 0 && options.omega < 1, str("Sac update: omega must lie in (0, 1), got ", options.omega));
    const int b = im.config.batch_size;
    const int uniform = static_cast<int>(std::floor(b * (1.0 - options.omega)));
    const int recent = static_cast<int>(std::floor(b * options.omega));
    buffer.sample_hybrid(uniform, recent, options.recent_steps, im.rng, im.batch);
  } else {
    buffer.sample(im.config.batch_size, im.rng, im.batch);
  }
  return update_on_batch(im.batch, step, options);
}

SacUpdateStats Sac::update_on_batch(const Batch& batch, int64_t step, const IntrinsicReward* intrinsic) {
  SacUpdateOptions options;
  options.intrinsic = intrinsic;
  return update_on_batch(batch, step, options);
}

SacUpdateStats Sac::update_on_batch(const Batch& batch, int64_t step, const SacUpdateOptions& options) {
  Impl& im = *impl_;
  const IntrinsicReward* intrinsic = options.intrinsic;
  const SacConfig& c = im.config;
  const int64_t n = batch.size();
  require(n > 0 && batch.obs.cols() == c.obs_dim && batch.next_obs.cols() == c.obs_dim &&
              batch.next_obs.rows() == n && batch.action.cols() == c.action_dim && batch.action.rows() == n &&
              batch.reward.rows() == n && batch.not_done_no_max.rows() == n,
          "Sac update: batch shapes do not match the agent's dims");
  require(!(intrinsic && options.bonus_weight != 0.0f), "Sac update: the RUNE bonus is not used in pre-training");
  // RUNE: the critic's reward r_hat + beta_t r_int (the actor's loss takes no reward).
  const Matrix* critic_reward = &batch.reward;
  if (options.bonus_weight != 0.0f) {
    require(batch.bonus.rows() == n && batch.bonus.cols() == 1,
            "Sac update: a bonus weight needs the batch's bonus column (a replay buffer with_bonus)");
    im.reward = batch.reward + options.bonus_weight * batch.bonus;
    critic_reward = &im.reward;
  }
  if (im.overlap) {
    const Matrix* reward = critic_reward;
    if (intrinsic) {
      (*intrinsic)(batch.obs, im.reward);
      require(im.reward.rows() == n && im.reward.cols() == 1,
              str("Sac update: intrinsic reward is ", im.reward.rows(), "x", im.reward.cols(), ", expected ", n,
                  "x1"));
      require(im.reward.allFinite(), "Sac update: intrinsic reward contains NaN or infinite values");
      reward = &im.reward;
    }
    // The same draws in the same order as the sequential update below.
    fill_normal(im.overlap_work.noise_next, n, c.action_dim, im.rng);
    if (step % c.actor_update_frequency == 0) fill_normal(im.overlap_work.noise_actor, n, c.action_dim, im.rng);
    const detail::OverlapNets nets{*im.actor,           *im.q1,
                                   *im.q2,              *im.target1,
                                   *im.target2,         *im.actor_optimizer,
                                   *im.critic_optimizer, *im.alpha_optimizer,
                                   im.log_alpha,        *im.pair};
    const SacUpdateStats stats = detail::overlapped_update(c, nets, batch, *reward, step, im.overlap_work);
    ++im.updates;
    return stats;
  }
  SacUpdateStats stats;
  auto clock = std::chrono::steady_clock::now();

  // Critic (§7.3 step 2), with the temperature from before this step's alpha update.
  const Matrix* reward = critic_reward;
  if (intrinsic) {
    (*intrinsic)(batch.obs, im.reward);
    require(im.reward.rows() == n && im.reward.cols() == 1,
            str("Sac update: intrinsic reward is ", im.reward.rows(), "x", im.reward.cols(), ", expected ", n,
                "x1"));
    require(im.reward.allFinite(), "Sac update: intrinsic reward contains NaN or infinite values");
    reward = &im.reward;
  }
  const float alpha = im.alpha();
  fill_normal(im.noise, n, c.action_dim, im.rng);
  im.actor->predict(batch.next_obs, im.next_output);
  tanh_gaussian_sample<float>(im.next_output, im.noise, c.log_std_min, c.log_std_max, im.next);
  concat_columns(batch.next_obs, im.next.action, im.next_obs_action);
  if (im.pair) {
    im.pair->run([&] { im.target1->predict(im.next_obs_action, im.target1_q); },
                 [&] { im.target2->predict(im.next_obs_action, im.target2_q); });
  } else {
    im.target1->predict(im.next_obs_action, im.target1_q);
    im.target2->predict(im.next_obs_action, im.target2_q);
  }
  im.y = *reward + c.discount * batch.not_done_no_max.cwiseProduct(im.target1_q.cwiseMin(im.target2_q) -
                                                                   alpha * im.next.log_prob);
  stats.ms_target = elapsed_ms(clock);
  im.critic_optimizer->zero_grad();
  concat_columns(batch.obs, batch.action, im.obs_action);
  stats.critic_loss = critic_loss(*im.q1, *im.q2, im.obs_action, im.y, true, &im.losses, im.pair.get());
  if (im.pair) {
    // Adam is elementwise: each critic's half on its own thread gives the same values as one step().
    const size_t split = im.q1->parameters().size();
    im.critic_optimizer->begin_step();
    im.pair->run([&] { im.critic_optimizer->apply_step(0, split); },
                 [&] { im.critic_optimizer->apply_step(split, im.critic_optimizer->num_parameters()); });
  } else {
    im.critic_optimizer->step();
  }
  stats.mean_q = im.y.cast<double>().mean();
  stats.ms_critic = elapsed_ms(clock);

  // Actor and temperature (§7.3 step 3).
  if (step % c.actor_update_frequency == 0) {
    fill_normal(im.noise, n, c.action_dim, im.rng);
    im.actor_optimizer->zero_grad();
    const ActorLossResult actor = actor_loss(*im.actor, *im.q1, *im.q2, batch.obs, im.noise, alpha,
                                             c.log_std_min, c.log_std_max, true, &im.losses, im.pair.get());
    im.actor_optimizer->step();
    stats.actor_loss = actor.loss;
    stats.entropy = -actor.mean_log_prob;
    stats.actor_updated = true;
    if (c.learnable_temperature) {
      float grad = 0;
      stats.alpha_loss = alpha_loss(log_alpha(), actor.mean_log_prob, c.target_entropy(), &grad);
      im.alpha_optimizer->zero_grad();
      im.log_alpha.mutable_grad()(0, 0) = grad;
      im.alpha_optimizer->step();
    }
  }
  stats.ms_actor = elapsed_ms(clock);

  // Target critic (§7.3 step 4).
  if (step % c.critic_target_update_frequency == 0) {
    im.target1->polyak_from(*im.q1, c.tau);
    im.target2->polyak_from(*im.q2, c.tau);
    stats.target_updated = true;
  }
  stats.ms_polyak = elapsed_ms(clock);
  ++im.updates;
  stats.alpha = im.alpha();
  return stats;
}

void Sac::save(const std::string& path) const {
  const Impl& im = *impl_;
  nn::BinaryWriter out;
  out.u32("obs_dim", im.config.obs_dim);
  out.u32("action_dim", im.config.action_dim);
  out.u32("num_hidden", static_cast<uint32_t>(im.config.hidden.size()));
  for (int width : im.config.hidden) out.u32("hidden", width);
  im.actor->write(out);
  im.q1->write(out);
  im.q2->write(out);
  im.target1->write(out);
  im.target2->write(out);
  out.f32("log_alpha", im.log_alpha.value()(0, 0));
  im.actor_optimizer->write(out);
  im.critic_optimizer->write(out);
  im.alpha_optimizer->write(out);
  out.i64("updates", im.updates);
  std::ostringstream rng_state;
  rng_state << impl_->rng.engine();
  out.text("rng", rng_state.str());
  out.save(path, "sac", kSacFileVersion);
}

void Sac::load(const std::string& path) {
  nn::BinaryReader in(path, "sac", kSacFileVersion);
  const SacConfig& c = impl_->config;
  const int obs_dim = static_cast<int>(in.u32("obs_dim")),
            action_dim = static_cast<int>(in.u32("action_dim"));
  const uint32_t num_hidden = in.u32("num_hidden");
  std::vector<int> hidden;
  for (uint32_t i = 0; i < num_hidden && i < 1000; ++i) hidden.push_back(static_cast<int>(in.u32("hidden")));
  if (obs_dim != c.obs_dim || action_dim != c.action_dim || hidden != c.hidden) {
    throw std::runtime_error(str("SAC checkpoint '", path, "': obs ", obs_dim, " action ", action_dim,
                                 " does not match this agent (obs ", c.obs_dim, " action ", c.action_dim,
                                 ") or its hidden sizes differ"));
  }
  // Read into a fresh agent and swap at the end, so a bad file leaves this one unchanged.
  auto fresh = std::make_unique<Impl>(c, 0);
  fresh->actor->read(in);
  fresh->q1->read(in);
  fresh->q2->read(in);
  fresh->target1->read(in);
  fresh->target2->read(in);
  const float log_alpha = in.f32("log_alpha");
  if (!std::isfinite(log_alpha))
    throw std::runtime_error(str("SAC checkpoint '", path, "': log_alpha is not finite"));
  fresh->log_alpha.mutable_value()(0, 0) = log_alpha;
  fresh->actor_optimizer->read(in);
  fresh->critic_optimizer->read(in);
  fresh->alpha_optimizer->read(in);
  fresh->updates = in.i64("updates");
  std::istringstream rng_state(in.text("rng"));
  rng_state >> fresh->rng.engine();
  if (rng_state.fail()) throw std::runtime_error(str("SAC checkpoint '", path, "': corrupt RNG state"));
  in.expect_end();
  impl_ = std::move(fresh);
}

}  // namespace surf::rl
