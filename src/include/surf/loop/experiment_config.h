// The resolved configuration of one experiment: defaults -> task section -> preset -> overrides, from the
// commented yaml that is the single source of defaults (launch/config/experiment.yaml).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace surf {

struct ScheduleConfig {
  int64_t seed_steps = 0;
  int64_t unsup_steps = 0;
  int64_t eval_every = 0;
  int eval_episodes = 0;
  int64_t checkpoint_every = 0;
};

struct FeedbackConfig {
  int budget = 0;
  int per_round = 0;
  int64_t interval = 0;
  std::string sampler;
  int oversampling = 0;
  int pool = 100;  // query pool: the last N complete episodes (reference 100, QPA 10)
  int segment = 0;
  std::string teacher;
  bool teacher_threshold_quirk = true;
};

struct SacSettings {
  std::vector<int> hidden;
  int batch = 0;
  double lr = 0, alpha_lr = 0, init_temperature = 0, discount = 0, tau = 0;
  int target_update_every = 0;
  double log_std_min = 0, log_std_max = 0;
};

struct RewardSettings {
  int ensemble = 0;
  std::vector<int> hidden;
  double lr = 0;
  int batch = 0;
  int pebble_epochs = 0;
  int surf_update = 0;
  int entropy_k = 0;
  bool entropy_std_quirk = true;
  double label_margin = 0;  // soft targets one-hot*(1-2m)+m (reference label_margin)
  bool skip_zero_gradient_rows = false;  // speed, ours: SurfUpdateConfig::skip_zero_gradient_rows
};

struct SurfSettings {
  bool ssl = true, tda = true;
  double threshold = 0, mu = 0, lambda = 0;
  int unlabelled_ratio = 0, window = 0, crop = 0;
  std::string augmentation;
};

// QPA's components (docs/beyond_surf.md); defaults = the yaml's (all off).
struct QpaSettings {
  bool augmentation = false;  // labelled loss over `crops` crops per pair, length U{H-15..H-5}
  int crops = 20;
  bool schedule = false;      // ceil(update * N_labelled / batch) steps, early stop at stop_accuracy
  int update = 2000;
  double stop_accuracy = 0.98;
  bool hybrid_replay = false;  // SAC batches part uniform, part from the last n episodes, while budget remains
  double omega = 0.5;
};

// RUNE's exploration bonus beta_t * std_i(r_hat_i) in the critic target.
struct RuneSettings {
  bool bonus = false;
  double beta0 = 0.05;
  double decay = 1e-5;  // rho
  // beta_t = beta0 (1 - rho)^t at global environment step t.
  double beta(int64_t step) const;
};

// PPE's components (docs/ppe.md): the Morse coverage net, the EXT behaviour policy, MDQ queries; all off.
struct PpeSettings {
  bool morse = false;         // train the Morse network after each reward update, on the labelled pairs' steps
  int iterations = 200;       // Adam steps per round (PPE App. F.2)
  double lambda = 5.0;        // kernel scale
  int uniform_actions = 10;   // uniform actions per state in the loss's negative term
  int batch = 256;            // labelled steps per Adam step
  double lr = 3e-4;
  std::vector<int> hidden = {256, 256, 256};
  bool ext = false;           // EXT behaviour policy for data collection once the Morse net is trained
  bool ext_after_budget = true;  // EXT also once the feedback budget is spent (false: the actor's samples then)
  double epsilon = 0.01;      // KL bound of EXT
  bool mdq = false;           // mixture-distribution queries from the second round on
  double kappa = 0.5;         // share of P_out pairs
  int candidates = 10;        // uniform candidate pairs per query that MDQ filters
  bool mdq_pool = false;      // MDQ over every segment of the pool, scored from D_m (instead of the candidates)
};

// DrQ-v2 from pixels (spec/pixels.md §1-3; docs/pixels.md). Used when observation = "pixels"; steps and the
// schedule then count AGENT steps (one render, `action_repeat` control steps each: frames = 2 x steps).
struct PixelSettings {
  int size = 84, action_repeat = 2, frame_stack = 3;
  std::string camera;  // empty: the task's (pixel_camera)
  int filters = 32, feature_dim = 50, hidden = 1024;
  double lr = 1e-4, discount = 0.99, tau = 0.01;
  int batch = 256, n_step = 3, update_every = 2, shift_pad = 4;
  double std_init = 1.0, std_final = 0.1, stddev_clip = 0.3;
  int64_t std_duration = 500000;  // agent steps
  int64_t replay_capacity = 1000000;  // transitions (agent steps)
  // SURF-pixel's pair buffers (S: 2000 labelled, 2000 x inv_label_ratio 5 unlabelled); the oldest go first.
  int64_t labelled_capacity = 2000, unlabelled_capacity = 10000;
  int reward_pass_pairs = 1;  // pairs per forward/backward pass of the pixel reward model (its memory bound)
  std::string reward_precision = "fp32";  // the pixel reward model's: fp32 (S) | bf16 (ours, an AVX512-BF16 CPU)
};

struct ExperimentConfig {
  std::string task, method, precision, results_dir, preset;
  std::string observation = "states";  // states | pixels
  uint64_t seed = 0;
  int64_t steps = 0;
  ScheduleConfig schedule;
  FeedbackConfig feedback;
  SacSettings sac;
  RewardSettings reward;
  SurfSettings surf;
  QpaSettings qpa;
  RuneSettings rune;
  PpeSettings ppe;
  PixelSettings pixels;

  bool pixels_run() const { return observation == "pixels"; }
  // The reward learning a method runs: "sac" (none), "pebble" or "surf". Method presets map to their base:
  // qpa, ppe -> pebble (their other differences are the option values of `methods.qpa` in the yaml); a preset
  // named surf_<name> or pebble_<name> (e.g. surf_qpa) runs the learner its name starts with.
  std::string learner_method() const;
  // The resolved configuration as yaml (written to each results folder and published by the nodes).
  std::string to_yaml() const;
  // Throws std::invalid_argument naming the first inconsistent value.
  void validate() const;
};

// The methods a configuration may name: the reward-learning bases and the papers' presets (qpa, ppe). Any
// other preset of the yaml's `methods` table is named after its learner, surf_<name> or pebble_<name>
// (is_method_preset_name), so a run's resolved configuration says which learner it ran without the table.
const std::vector<std::string>& known_methods();
// True for qpa, ppe and names of the form surf_<name> / pebble_<name> (<name>: lower-case letters, digits, _).
bool is_method_preset_name(const std::string& method);

// Loads `path`, applies the `methods.<method>` section of a method preset (qpa), then the `tasks.<task>` section of the task chosen (after overrides), then `presets.<preset>`,
// then each override "dotted.key=value" (e.g. "feedback.budget=50", "sac.hidden=[256,256]"), and validates.
// An empty `preset` is the file's default_preset.
// An unknown key anywhere (file sections or overrides) is an error that names it, so typos never pass silently.
ExperimentConfig load_experiment_config(const std::string& path, const std::string& preset,
                                        const std::vector<std::string>& overrides);

// Reads a run folder's config.yaml (the resolved configuration written by RunRecorder, with its commit).
ExperimentConfig load_resolved_config(const std::string& path);
// The same from yaml text (e.g. the latched /surf/config topic); `source` names it in errors. Keys other than
// the configuration's and the metadata "commit", "run_folder", "preset" are errors, as in a file.
ExperimentConfig parse_resolved_config_text(const std::string& yaml_text, const std::string& source);

// `config` with each override "dotted.key=value" applied (as load_experiment_config does), validated. Every key
// must be one of the configuration's; the preset is kept. E.g. a replay that trains other reward settings on a
// recorded run's experience. Changing `method` to a preset (qpa) is an error: its values live in the yaml.
ExperimentConfig with_overrides(const ExperimentConfig& config, const std::vector<std::string>& overrides);

// `config` with the method preset `method` (qpa, ppe) of the file at `path` applied over it: methods.<method>, then
// tasks.<task>.methods.<method>, then the file's presets.<config.preset> for the keys those set (as a run's
// preset comes after its method preset), and `method` set. E.g. train_offline --method qpa on a SURF run's bag.
// Unlike a run's loading, a key the method preset sets loses the config's own override of it.
ExperimentConfig with_method_preset(const ExperimentConfig& config, const std::string& method,
                                    const std::string& path);

// Where the shipped experiment.yaml is: $SURF_CONFIG if set, else the source tree's launch/config/experiment.yaml.
std::string default_experiment_config_path();

}  // namespace surf
