// GCC 12 reports a false -Wmaybe-uninitialized inside Eigen's AVX-512 min/max/tanh kernels.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

#include "rl/sac_overlapped_update.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "surf/nn/loss.h"
#include "surf/nn/threading.h"

namespace surf::rl::detail {

namespace {

double elapsed_ms(std::chrono::steady_clock::time_point& since) {
  const auto now = std::chrono::steady_clock::now();
  const double ms = std::chrono::duration<double, std::milli>(now - since).count();
  since = now;
  return ms;
}

double largest_product_flops(const SacConfig& c, int input_dim, int output_dim) {
  double largest = 0, in = input_dim;
  std::vector<int> widths = c.hidden;
  widths.push_back(output_dim);
  for (int width : widths) {
    largest = std::max(largest, 2.0 * c.batch_size * in * width);
    in = width;
  }
  return largest;
}

}  // namespace

bool overlapped_update_applies(const SacConfig& c) {
  if (!c.parallel_critics || nn::max_threads() < 2) return false;
  const double actor = largest_product_flops(c, c.obs_dim, 2 * c.action_dim);
  const double critic = largest_product_flops(c, c.obs_dim + c.action_dim, 1);
  return std::max(actor, critic) < nn::parallel_min_flops();
}

SacUpdateStats overlapped_update(const SacConfig& c, const OverlapNets& nets, const Batch& batch,
                                 const Matrix& reward, int64_t step, OverlapWorkspace& w) {
  SacUpdateStats stats;
  auto clock = std::chrono::steady_clock::now();
  const int64_t n = batch.size();
  const int dim = c.action_dim;
  const bool actor_step = step % c.actor_update_frequency == 0;
  const bool target_step = step % c.critic_target_update_frequency == 0;
  const float alpha = std::exp(nets.log_alpha.value()(0, 0));
  nets.critic_optimizer.zero_grad();
  if (actor_step) nets.actor_optimizer.zero_grad();
  concat_columns(batch.obs, batch.action, w.obs_action);

  // The actor on the next and (actor steps) the current observations | both critics on the batch. The actor
  // loss's forward pass only needs the actor's weights, which the critic step does not change.
  const Matrix* q1_out = nullptr;
  const Matrix* q2_out = nullptr;
  nets.pair.run(
      [&] {
        nets.actor.predict(batch.next_obs, w.next_output);
        tanh_gaussian_sample<float>(w.next_output, w.noise_next, c.log_std_min, c.log_std_max, w.next);
        concat_columns(batch.next_obs, w.next.action, w.next_obs_action);
        if (!actor_step) return;
        tanh_gaussian_sample<float>(nets.actor.forward(batch.obs), w.noise_actor, c.log_std_min, c.log_std_max,
                                    w.actor.sample);
        concat_columns(batch.obs, w.actor.sample.action, w.actor.obs_action);
      },
      [&] {
        q1_out = &nets.q1.forward(w.obs_action);
        q2_out = &nets.q2.forward(w.obs_action);
      });
  nets.pair.run([&] { nets.target1.predict(w.next_obs_action, w.target1_q); },
                [&] { nets.target2.predict(w.next_obs_action, w.target2_q); });
  w.y = reward + c.discount * batch.not_done_no_max.cwiseProduct(w.target1_q.cwiseMin(w.target2_q) -
                                                                 alpha * w.next.log_prob);
  stats.ms_target = elapsed_ms(clock);

  // Critic step: each critic's loss and backward on its own thread, then Adam split at the nets' boundary.
  double loss1 = 0, loss2 = 0;
  nets.pair.run(
      [&] {
        loss1 = nn::mse_loss(*q1_out, w.y, &w.critic_grad1);
        nets.q1.backward(w.critic_grad1, nn::GradMode::kParamsOnly);
      },
      [&] {
        loss2 = nn::mse_loss(*q2_out, w.y, &w.critic_grad2);
        nets.q2.backward(w.critic_grad2, nn::GradMode::kParamsOnly);
      });
  stats.critic_loss = loss1 + loss2;
  const size_t split = nets.q1.parameters().size();
  nets.critic_optimizer.begin_step();
  nets.pair.run([&] { nets.critic_optimizer.apply_step(0, split); },
                [&] { nets.critic_optimizer.apply_step(split, nets.critic_optimizer.num_parameters()); });
  stats.mean_q = w.y.cast<double>().mean();
  stats.ms_critic = elapsed_ms(clock);

  auto polyak = [&] {
    if (!target_step) return;
    nets.target1.polyak_from(nets.q1, c.tau);
    nets.target2.polyak_from(nets.q2, c.tau);
  };
  if (!actor_step) {
    polyak();
    stats.target_updated = target_step;
    stats.ms_polyak = elapsed_ms(clock);
    stats.alpha = std::exp(nets.log_alpha.value()(0, 0));
    return stats;
  }
  // Actor loss through the updated critics (as actor_loss() in sac_losses.cpp, its critic passes side by side).
  SacLossWorkspace& a = w.actor;
  nets.pair.run([&] { a.value1 = nets.q1.forward(a.obs_action); },
                [&] { a.value2 = nets.q2.forward(a.obs_action); });
  ActorLossResult actor;
  actor.mean_log_prob = a.sample.log_prob.cast<double>().mean();
  actor.mean_min_q = a.value1.cwiseMin(a.value2).cast<double>().mean();
  actor.loss = alpha * actor.mean_log_prob - actor.mean_min_q;
  const float scale = -1.0f / static_cast<float>(n);
  a.grad1.resize(n, 1);
  a.grad2.resize(n, 1);
  for (int64_t b = 0; b < n; ++b) {
    const bool first = a.value1(b, 0) <= a.value2(b, 0);
    a.grad1(b, 0) = first ? scale : 0.0f;
    a.grad2(b, 0) = first ? 0.0f : scale;
  }
  const Matrix* input_grad1 = nullptr;
  const Matrix* input_grad2 = nullptr;
  nets.pair.run([&] { input_grad1 = &nets.q1.backward(a.grad1, nn::GradMode::kInputOnly); },
                [&] { input_grad2 = &nets.q2.backward(a.grad2, nn::GradMode::kInputOnly); });
  a.grad_action = input_grad1->rightCols(dim) + input_grad2->rightCols(dim);
  a.grad_log_prob.setConstant(n, 1, alpha / static_cast<float>(n));
  tanh_gaussian_backward<float>(a.sample, w.noise_actor, a.grad_action, a.grad_log_prob, c.log_std_min,
                                c.log_std_max, a.grad_output);
  // The actor's backward with each layer's two gradient products side by side, then its Adam step | the
  // Polyak update (it reads only the critics).
  nets.actor.backward(a.grad_output, nn::GradMode::kParamsOnly, &nets.pair);
  nets.pair.run([&] { nets.actor_optimizer.step(); }, polyak);
  stats.actor_loss = actor.loss;
  stats.entropy = -actor.mean_log_prob;
  stats.actor_updated = true;
  stats.target_updated = target_step;
  if (c.learnable_temperature) {
    float grad = 0;
    stats.alpha_loss = alpha_loss(nets.log_alpha.value()(0, 0), actor.mean_log_prob, c.target_entropy(), &grad);
    nets.alpha_optimizer.zero_grad();
    nets.log_alpha.mutable_grad()(0, 0) = grad;
    nets.alpha_optimizer.step();
  }
  stats.ms_actor = elapsed_ms(clock);
  stats.alpha = std::exp(nets.log_alpha.value()(0, 0));
  return stats;
}

}  // namespace surf::rl::detail
