#include "surf/loop/algorithm_configs.h"

#include "surf/nn/precision.h"

namespace surf {

SegmentGeometry segment_geometry(const ExperimentConfig& c) {
  SegmentGeometry g;
  g.label_steps = c.feedback.segment;
  g.margin = c.learner_method() == "surf" ? c.surf.window : 0;
  g.validate();
  return g;
}

rl::SacConfig sac_config(const ExperimentConfig& c, int obs_dim, int action_dim) {
  rl::SacConfig s;
  s.obs_dim = obs_dim;
  s.action_dim = action_dim;
  s.hidden = c.sac.hidden;
  s.batch_size = c.sac.batch;
  s.actor_lr = s.critic_lr = static_cast<float>(c.sac.lr);
  s.alpha_lr = static_cast<float>(c.sac.alpha_lr);
  s.discount = static_cast<float>(c.sac.discount);
  s.tau = static_cast<float>(c.sac.tau);
  s.critic_target_update_frequency = c.sac.target_update_every;
  s.init_temperature = static_cast<float>(c.sac.init_temperature);
  s.log_std_min = static_cast<float>(c.sac.log_std_min);
  s.log_std_max = static_cast<float>(c.sac.log_std_max);
  s.precision = nn::parse_precision(c.precision);
  s.validate();
  return s;
}

reward::RewardEnsembleConfig reward_ensemble_config(const ExperimentConfig& c, int obs_dim, int action_dim) {
  reward::RewardEnsembleConfig e;
  e.obs_dim = obs_dim;
  e.action_dim = action_dim;
  e.members = c.reward.ensemble;
  e.hidden = c.reward.hidden;
  e.lr = static_cast<float>(c.reward.lr);
  e.precision = nn::parse_precision(c.precision);
  return e;
}

teacher::TeacherConfig teacher_config(const ExperimentConfig& c, const SegmentGeometry& segment,
                                      int episode_length) {
  teacher::TeacherConfig t = teacher::teacher_preset(c.feedback.teacher);
  t.threshold_double_multiplication = c.feedback.teacher_threshold_quirk;
  t.segment = segment;
  t.episode_length = episode_length;
  return t;
}

reward::QpaCropConfig qpa_crop_config(const ExperimentConfig& c, const SegmentGeometry& segment) {
  reward::QpaCropConfig q;
  q.segment_length = segment.stored_steps();
  q.window_start = segment.label_start();
  q.window_steps = segment.label_steps;
  q.crops = c.qpa.crops;
  return q;
}

bool uses_iteration_walk(const ExperimentConfig& c) { return c.learner_method() == "surf" || c.qpa.schedule; }

reward::PebbleUpdateConfig pebble_update_config(const ExperimentConfig& c, const SegmentGeometry& segment) {
  reward::PebbleUpdateConfig u;
  u.max_epochs = c.reward.pebble_epochs;
  u.batch_size = c.reward.batch;
  u.label_margin = c.reward.label_margin;
  u.qpa_crops = c.qpa.augmentation;
  if (u.qpa_crops) u.qpa = qpa_crop_config(c, segment);
  return u;
}

reward::PebbleUpdateConfig pebble_update_config(const ExperimentConfig& c) {
  return pebble_update_config(c, segment_geometry(c));
}

reward::SurfUpdateConfig surf_update_config(const ExperimentConfig& c, const SegmentGeometry& segment) {
  reward::SurfUpdateConfig u;
  u.reward_update = c.reward.surf_update;
  u.batch_size = c.reward.batch;
  u.mu = static_cast<int>(c.surf.mu);
  u.lambda = c.surf.lambda;
  u.tau = c.surf.threshold;
  u.ssl = c.surf.ssl;
  u.tda = c.surf.tda;
  u.crop.segment_length = segment.stored_steps();
  u.crop.base_length = segment.label_steps;
  u.crop.crop_range = c.surf.crop;
  if (c.surf.augmentation == "ras") u.augmentation.kind = reward::StateAugmentation::kRandomAmplitudeScaling;
  if (c.surf.augmentation == "gaussian") u.augmentation.kind = reward::StateAugmentation::kGaussianNoise;
  u.label_margin = c.reward.label_margin;
  u.skip_zero_gradient_rows = c.reward.skip_zero_gradient_rows;
  if (c.learner_method() != "surf") {  // QPA's schedule on PEBBLE: the walk without SURF's parts
    u.ssl = u.tda = false;
    u.crop.crop_range = 0;
  }
  if (c.qpa.schedule) {
    u.reward_update = c.qpa.update;
    u.stop_accuracy = c.qpa.stop_accuracy;
  }
  u.qpa_crops = c.qpa.augmentation;
  if (u.qpa_crops) u.qpa = qpa_crop_config(c, segment);
  return u;
}

}  // namespace surf
