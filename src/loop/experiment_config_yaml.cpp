// ExperimentConfig::to_yaml: the resolved configuration as a run folder's config.yaml (every key, in the order of
// launch/config/experiment.yaml), which load_resolved_config reads back. Apart from the loader, so that each file
// stays one concern.
#include <yaml-cpp/yaml.h>

#include <string>
#include <vector>

#include "loop/pixel_settings.h"
#include "surf/loop/experiment_config.h"

namespace surf {

std::string ExperimentConfig::to_yaml() const {
  YAML::Emitter out;
  auto seq = [&](const std::vector<int>& v) {
    out << YAML::Flow << YAML::BeginSeq;
    for (int x : v) out << x;
    out << YAML::EndSeq;
  };
  out << YAML::BeginMap;
  out << YAML::Key << "preset" << YAML::Value << preset;
  out << YAML::Key << "task" << YAML::Value << task << YAML::Key << "method" << YAML::Value << method;
  out << YAML::Key << "seed" << YAML::Value << seed << YAML::Key << "steps" << YAML::Value << steps;
  out << YAML::Key << "precision" << YAML::Value << precision;
  out << YAML::Key << "results_dir" << YAML::Value << results_dir;
  out << YAML::Key << "schedule" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "seed_steps" << YAML::Value << schedule.seed_steps;
  out << YAML::Key << "unsup_steps" << YAML::Value << schedule.unsup_steps;
  out << YAML::Key << "eval_every" << YAML::Value << schedule.eval_every;
  out << YAML::Key << "eval_episodes" << YAML::Value << schedule.eval_episodes;
  out << YAML::Key << "checkpoint_every" << YAML::Value << schedule.checkpoint_every << YAML::EndMap;
  out << YAML::Key << "feedback" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "budget" << YAML::Value << feedback.budget;
  out << YAML::Key << "per_round" << YAML::Value << feedback.per_round;
  out << YAML::Key << "interval" << YAML::Value << feedback.interval;
  out << YAML::Key << "sampler" << YAML::Value << feedback.sampler;
  out << YAML::Key << "oversampling" << YAML::Value << feedback.oversampling;
  out << YAML::Key << "pool" << YAML::Value << feedback.pool;
  out << YAML::Key << "segment" << YAML::Value << feedback.segment;
  out << YAML::Key << "teacher" << YAML::Value << feedback.teacher;
  out << YAML::Key << "teacher_threshold_quirk" << YAML::Value << feedback.teacher_threshold_quirk << YAML::EndMap;
  out << YAML::Key << "sac" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "hidden" << YAML::Value;
  seq(sac.hidden);
  out << YAML::Key << "batch" << YAML::Value << sac.batch << YAML::Key << "lr" << YAML::Value << sac.lr;
  out << YAML::Key << "alpha_lr" << YAML::Value << sac.alpha_lr;
  out << YAML::Key << "init_temperature" << YAML::Value << sac.init_temperature;
  out << YAML::Key << "discount" << YAML::Value << sac.discount << YAML::Key << "tau" << YAML::Value << sac.tau;
  out << YAML::Key << "target_update_every" << YAML::Value << sac.target_update_every;
  out << YAML::Key << "log_std_bounds" << YAML::Value << YAML::Flow << YAML::BeginSeq << sac.log_std_min
      << sac.log_std_max << YAML::EndSeq << YAML::EndMap;
  out << YAML::Key << "reward" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "ensemble" << YAML::Value << reward.ensemble << YAML::Key << "hidden" << YAML::Value;
  seq(reward.hidden);
  out << YAML::Key << "lr" << YAML::Value << reward.lr << YAML::Key << "batch" << YAML::Value << reward.batch;
  out << YAML::Key << "pebble_epochs" << YAML::Value << reward.pebble_epochs;
  out << YAML::Key << "surf_update" << YAML::Value << reward.surf_update;
  out << YAML::Key << "entropy_k" << YAML::Value << reward.entropy_k;
  out << YAML::Key << "entropy_std_quirk" << YAML::Value << reward.entropy_std_quirk;
  out << YAML::Key << "label_margin" << YAML::Value << reward.label_margin;
  out << YAML::Key << "skip_zero_gradient_rows" << YAML::Value << reward.skip_zero_gradient_rows
      << YAML::EndMap;
  out << YAML::Key << "surf" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "ssl" << YAML::Value << surf.ssl << YAML::Key << "tda" << YAML::Value << surf.tda;
  out << YAML::Key << "threshold" << YAML::Value << surf.threshold << YAML::Key << "mu" << YAML::Value << surf.mu;
  out << YAML::Key << "lambda" << YAML::Value << surf.lambda;
  out << YAML::Key << "unlabelled_ratio" << YAML::Value << surf.unlabelled_ratio;
  out << YAML::Key << "window" << YAML::Value << surf.window << YAML::Key << "crop" << YAML::Value << surf.crop;
  out << YAML::Key << "augmentation" << YAML::Value << surf.augmentation << YAML::EndMap;
  out << YAML::Key << "qpa" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "augmentation" << YAML::Value << qpa.augmentation;
  out << YAML::Key << "crops" << YAML::Value << qpa.crops;
  out << YAML::Key << "schedule" << YAML::Value << qpa.schedule;
  out << YAML::Key << "update" << YAML::Value << qpa.update;
  out << YAML::Key << "stop_accuracy" << YAML::Value << qpa.stop_accuracy;
  out << YAML::Key << "hybrid_replay" << YAML::Value << qpa.hybrid_replay;
  out << YAML::Key << "omega" << YAML::Value << qpa.omega << YAML::EndMap;
  out << YAML::Key << "rune" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "bonus" << YAML::Value << rune.bonus;
  out << YAML::Key << "beta0" << YAML::Value << rune.beta0;
  out << YAML::Key << "decay" << YAML::Value << rune.decay << YAML::EndMap;
  out << YAML::Key << "ppe" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "morse" << YAML::Value << ppe.morse;
  out << YAML::Key << "iterations" << YAML::Value << ppe.iterations;
  out << YAML::Key << "lambda" << YAML::Value << ppe.lambda;
  out << YAML::Key << "uniform_actions" << YAML::Value << ppe.uniform_actions;
  out << YAML::Key << "batch" << YAML::Value << ppe.batch;
  out << YAML::Key << "lr" << YAML::Value << ppe.lr;
  out << YAML::Key << "hidden" << YAML::Value;
  seq(ppe.hidden);
  out << YAML::Key << "ext" << YAML::Value << ppe.ext;
  out << YAML::Key << "ext_after_budget" << YAML::Value << ppe.ext_after_budget;
  out << YAML::Key << "epsilon" << YAML::Value << ppe.epsilon;
  out << YAML::Key << "mdq" << YAML::Value << ppe.mdq;
  out << YAML::Key << "kappa" << YAML::Value << ppe.kappa;
  out << YAML::Key << "candidates" << YAML::Value << ppe.candidates;
  out << YAML::Key << "mdq_pool" << YAML::Value << ppe.mdq_pool << YAML::EndMap;
  emit_pixel_settings(out, *this);
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

}  // namespace surf
