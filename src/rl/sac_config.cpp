#include "surf/rl/sac_config.h"

#include <cmath>

#include "surf/common/check.h"

namespace surf::rl {

void SacConfig::validate() const {
  require(obs_dim > 0, str("SacConfig: obs_dim must be > 0, got ", obs_dim));
  require(action_dim > 0, str("SacConfig: action_dim must be > 0, got ", action_dim));
  require(!hidden.empty(), "SacConfig: hidden must list at least one layer");
  for (int width : hidden) require(width > 0, str("SacConfig: hidden width must be > 0, got ", width));
  require(batch_size > 0, str("SacConfig: batch_size must be > 0, got ", batch_size));
  for (float lr : {actor_lr, critic_lr, alpha_lr}) {
    require(std::isfinite(lr) && lr > 0, str("SacConfig: learning rates must be > 0, got ", lr));
  }
  require(discount >= 0 && discount <= 1, str("SacConfig: discount must be in [0, 1], got ", discount));
  require(tau >= 0 && tau <= 1, str("SacConfig: tau must be in [0, 1], got ", tau));
  require(critic_target_update_frequency > 0 && actor_update_frequency > 0,
          "SacConfig: update frequencies must be > 0");
  require(init_temperature > 0, str("SacConfig: init_temperature must be > 0, got ", init_temperature));
  require(log_std_min < log_std_max, "SacConfig: log_std_min must be < log_std_max");
}

SacConfig SacConfig::dmcontrol(int obs_dim, int action_dim) {
  SacConfig c;
  c.obs_dim = obs_dim;
  c.action_dim = action_dim;
  c.hidden = {1024, 1024};
  c.batch_size = 1024;
  c.actor_lr = c.critic_lr = 5e-4f;
  return c;
}

SacConfig SacConfig::metaworld(int obs_dim, int action_dim) {
  SacConfig c;
  c.obs_dim = obs_dim;
  c.action_dim = action_dim;
  c.hidden = {256, 256, 256};
  c.batch_size = 512;
  c.actor_lr = c.critic_lr = 3e-4f;
  return c;
}

SacConfig SacConfig::small(int obs_dim, int action_dim) {
  SacConfig c;
  c.obs_dim = obs_dim;
  c.action_dim = action_dim;
  c.hidden = {256, 256};
  c.batch_size = 256;
  c.actor_lr = c.critic_lr = 5e-4f;
  return c;
}

SacConfig SacConfig::preset(const std::string& name, int obs_dim, int action_dim) {
  if (name == "dmcontrol") return dmcontrol(obs_dim, action_dim);
  if (name == "metaworld") return metaworld(obs_dim, action_dim);
  if (name == "small") return small(obs_dim, action_dim);
  throw std::invalid_argument(str("unknown SAC preset '", name, "' (dmcontrol, metaworld, small)"));
}

}  // namespace surf::rl
