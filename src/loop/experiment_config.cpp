#include "surf/loop/experiment_config.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>

#include "surf/common/check.h"
#include "loop/method_names.h"
#include "loop/pixel_settings.h"
#include "surf/loop/config_flags.h"

#ifndef SURF_CONFIG_DEFAULT
#define SURF_CONFIG_DEFAULT "launch/config/experiment.yaml"
#endif

namespace surf {
namespace {

// Deep merge of `overlay` onto a copy of `base`. Every key of the overlay must exist in `schema` (the defaults
// block), so a typo in a task section, a preset or an override is an error.
YAML::Node merged(const YAML::Node& base, const YAML::Node& overlay, const YAML::Node& schema,
                  const std::string& where, const std::string& prefix) {
  YAML::Node out = YAML::Clone(base);
  if (!overlay || overlay.IsNull()) return out;
  require(overlay.IsMap(), str(where, ": '", prefix.empty() ? "<root>" : prefix, "' must be a mapping"));
  for (const auto& item : overlay) {
    const std::string key = item.first.as<std::string>();
    const std::string path = prefix.empty() ? key : prefix + "." + key;
    require(schema[key].IsDefined(), str(where, ": unknown key '", path, "'"));
    if (schema[key].IsMap()) {
      out[key] = merged(base[key], item.second, schema[key], where, path);
    } else {
      require(!item.second.IsMap(), str(where, ": '", path, "' takes a value, not a mapping"));
      out[key] = YAML::Clone(item.second);
    }
  }
  return out;
}

// "a.b.c=value" -> {a: {b: {c: value}}}, the value parsed as yaml ("[256, 256]", "true", "1e-4", "text").
YAML::Node override_node(const std::string& text) {
  const auto eq = text.find('=');
  require(eq != std::string::npos && eq > 0, str("override '", text, "' is not of the form key=value"));
  const std::string path = text.substr(0, eq);
  YAML::Node value;
  try {
    value = YAML::Load(text.substr(eq + 1));
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(str("override '", text, "': bad value: ", e.what()));
  }
  std::vector<std::string> keys;
  std::stringstream ss(path);
  for (std::string k; std::getline(ss, k, '.');) keys.push_back(k);
  YAML::Node node = value;
  for (auto it = keys.rbegin(); it != keys.rend(); ++it) {
    YAML::Node parent(YAML::NodeType::Map);
    parent[*it] = node;
    node = parent;
  }
  return node;
}

// Typed reads that remember which keys were consumed, so a key the code does not know is reported too.
class Reader {
 public:
  Reader(const YAML::Node& root) : root_(root) {}
  template <typename T>
  T get(const std::string& path) {
    consumed_.insert(path);
    YAML::Node node = lookup(path);
    try {
      return node.as<T>();
    } catch (const YAML::Exception&) {
      throw std::invalid_argument(str("config: '", path, "' has the wrong type"));
    }
  }
  // For keys added after run folders and bags already existed: a resolved configuration written before the key
  // reads as `legacy`, the value that reproduces what those runs did. New files always hold the key.
  template <typename T>
  T get_or(const std::string& path, const T& legacy) {
    consumed_.insert(path);
    return defined(path) ? get<T>(path) : legacy;
  }
  void require_all_consumed() const {
    std::function<void(const YAML::Node&, const std::string&)> walk = [&](const YAML::Node& n,
                                                                         const std::string& prefix) {
      for (const auto& item : n) {
        const std::string path = (prefix.empty() ? "" : prefix + ".") + item.first.as<std::string>();
        if (item.second.IsMap()) {
          walk(item.second, path);
        } else {
          require(consumed_.count(path) > 0, str("config: key '", path, "' is not used by this version"));
        }
      }
    };
    walk(root_, "");
  }

 private:
  bool defined(const std::string& path) const {
    YAML::Node node = YAML::Clone(root_);
    std::stringstream ss(path);
    for (std::string k; std::getline(ss, k, '.');) {
      if (!node.IsMap() || !node[k].IsDefined()) return false;
      node = node[k];
    }
    return true;
  }
  YAML::Node lookup(const std::string& path) const {
    YAML::Node node = YAML::Clone(root_);
    std::stringstream ss(path);
    for (std::string k; std::getline(ss, k, '.');) {
      require(node.IsMap() && node[k].IsDefined(), str("config: missing key '", path, "'"));
      node = node[k];
    }
    return node;
  }
  YAML::Node root_;
  std::set<std::string> consumed_;
};

ExperimentConfig read_config(const YAML::Node& given) {
  ExperimentConfig c;
  YAML::Node root = YAML::Clone(given);
  take_pixel_settings(root, c);
  Reader r(root);
  c.task = r.get<std::string>("task");
  c.method = r.get<std::string>("method");
  c.seed = r.get<uint64_t>("seed");
  c.steps = r.get<int64_t>("steps");
  c.precision = r.get<std::string>("precision");
  c.results_dir = r.get<std::string>("results_dir");

  c.schedule.seed_steps = r.get<int64_t>("schedule.seed_steps");
  c.schedule.unsup_steps = r.get<int64_t>("schedule.unsup_steps");
  c.schedule.eval_every = r.get<int64_t>("schedule.eval_every");
  c.schedule.eval_episodes = r.get<int>("schedule.eval_episodes");
  c.schedule.checkpoint_every = r.get<int64_t>("schedule.checkpoint_every");

  c.feedback.budget = r.get<int>("feedback.budget");
  c.feedback.per_round = r.get<int>("feedback.per_round");
  c.feedback.interval = r.get<int64_t>("feedback.interval");
  c.feedback.sampler = r.get<std::string>("feedback.sampler");
  c.feedback.oversampling = r.get<int>("feedback.oversampling");
  c.feedback.pool = r.get_or<int>("feedback.pool", 100);
  c.feedback.segment = r.get<int>("feedback.segment");
  c.feedback.teacher = r.get<std::string>("feedback.teacher");
  c.feedback.teacher_threshold_quirk = r.get<bool>("feedback.teacher_threshold_quirk");

  c.sac.hidden = r.get<std::vector<int>>("sac.hidden");
  c.sac.batch = r.get<int>("sac.batch");
  c.sac.lr = r.get<double>("sac.lr");
  c.sac.alpha_lr = r.get<double>("sac.alpha_lr");
  c.sac.init_temperature = r.get<double>("sac.init_temperature");
  c.sac.discount = r.get<double>("sac.discount");
  c.sac.tau = r.get<double>("sac.tau");
  c.sac.target_update_every = r.get<int>("sac.target_update_every");
  const auto bounds = r.get<std::vector<double>>("sac.log_std_bounds");
  require(bounds.size() == 2 && bounds[0] < bounds[1], "config: sac.log_std_bounds must be [min, max]");
  c.sac.log_std_min = bounds[0];
  c.sac.log_std_max = bounds[1];

  c.reward.ensemble = r.get<int>("reward.ensemble");
  c.reward.hidden = r.get<std::vector<int>>("reward.hidden");
  c.reward.lr = r.get<double>("reward.lr");
  c.reward.batch = r.get<int>("reward.batch");
  c.reward.pebble_epochs = r.get<int>("reward.pebble_epochs");
  c.reward.surf_update = r.get<int>("reward.surf_update");
  c.reward.entropy_k = r.get<int>("reward.entropy_k");
  c.reward.entropy_std_quirk = r.get<bool>("reward.entropy_std_quirk");
  c.reward.label_margin = r.get_or<double>("reward.label_margin", 0.0);
  c.reward.skip_zero_gradient_rows = r.get_or<bool>("reward.skip_zero_gradient_rows", false);  // added later

  c.surf.ssl = r.get<bool>("surf.ssl");
  c.surf.tda = r.get<bool>("surf.tda");
  c.surf.threshold = r.get<double>("surf.threshold");
  c.surf.mu = r.get<double>("surf.mu");
  c.surf.lambda = r.get<double>("surf.lambda");
  c.surf.unlabelled_ratio = r.get<int>("surf.unlabelled_ratio");
  c.surf.window = r.get<int>("surf.window");
  c.surf.crop = r.get<int>("surf.crop");
  c.surf.augmentation = r.get<std::string>("surf.augmentation");

  // Added with issue 18: resolved configurations written before read as "off" (what those runs did).
  const QpaSettings qpa_off;
  c.qpa.augmentation = r.get_or<bool>("qpa.augmentation", false);
  c.qpa.crops = r.get_or<int>("qpa.crops", qpa_off.crops);
  c.qpa.schedule = r.get_or<bool>("qpa.schedule", false);
  c.qpa.update = r.get_or<int>("qpa.update", qpa_off.update);
  c.qpa.stop_accuracy = r.get_or<double>("qpa.stop_accuracy", qpa_off.stop_accuracy);
  c.qpa.hybrid_replay = r.get_or<bool>("qpa.hybrid_replay", false);
  c.qpa.omega = r.get_or<double>("qpa.omega", qpa_off.omega);
  const RuneSettings rune_off;
  c.rune.bonus = r.get_or<bool>("rune.bonus", false);
  c.rune.beta0 = r.get_or<double>("rune.beta0", rune_off.beta0);
  c.rune.decay = r.get_or<double>("rune.decay", rune_off.decay);
  const PpeSettings ppe_off;
  c.ppe.morse = r.get_or<bool>("ppe.morse", false);
  c.ppe.iterations = r.get_or<int>("ppe.iterations", ppe_off.iterations);
  c.ppe.lambda = r.get_or<double>("ppe.lambda", ppe_off.lambda);
  c.ppe.uniform_actions = r.get_or<int>("ppe.uniform_actions", ppe_off.uniform_actions);
  c.ppe.batch = r.get_or<int>("ppe.batch", ppe_off.batch);
  c.ppe.lr = r.get_or<double>("ppe.lr", ppe_off.lr);
  c.ppe.hidden = r.get_or<std::vector<int>>("ppe.hidden", ppe_off.hidden);
  c.ppe.ext = r.get_or<bool>("ppe.ext", false);
  c.ppe.ext_after_budget = r.get_or<bool>("ppe.ext_after_budget", true);  // absent in runs before the option
  c.ppe.epsilon = r.get_or<double>("ppe.epsilon", ppe_off.epsilon);
  c.ppe.mdq = r.get_or<bool>("ppe.mdq", false);
  c.ppe.kappa = r.get_or<double>("ppe.kappa", ppe_off.kappa);
  c.ppe.candidates = r.get_or<int>("ppe.candidates", ppe_off.candidates);
  c.ppe.mdq_pool = r.get_or<bool>("ppe.mdq_pool", false);  // absent in runs before the option
  r.require_all_consumed();
  return c;
}

YAML::Node load_yaml_file(const std::string& path) {
  try {
    return YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw std::invalid_argument(str("config: cannot read '", path, "'"));
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(str("config: '", path, "' is not valid yaml: ", e.what()));
  }
}

void require_one_of(const std::string& key, const std::string& value, const std::vector<std::string>& allowed) {
  for (const auto& a : allowed)
    if (value == a) return;
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
  throw std::invalid_argument(str("config: ", key, " = '", value, "' is not one of: ", list));
}

bool uses_disagreement(const std::string& sampler) {
  return sampler == "disagreement" || sampler == "kcenter_disagreement";
}

}  // namespace

double RuneSettings::beta(int64_t step) const {
  return beta0 * std::pow(1.0 - decay, static_cast<double>(step));
}

void ExperimentConfig::validate() const {
  require_known_method(method);
  require_one_of("precision", precision, {"auto", "fp32", "bf16"});
  require_one_of("feedback.sampler", feedback.sampler,
                 {"uniform", "disagreement", "entropy", "kcenter", "kcenter_disagreement", "kcenter_entropy", "gap"});
  require_one_of("feedback.teacher", feedback.teacher, {"oracle", "noisy", "myopic", "mistake", "skip", "equal"});
  require_one_of("surf.augmentation", surf.augmentation, {"none", "ras", "gaussian"});
  require(steps > 0, "config: steps must be > 0");
  require(schedule.seed_steps >= 0 && schedule.unsup_steps >= 0, "config: schedule steps must be >= 0");
  require(schedule.eval_every > 0 && schedule.eval_episodes > 0, "config: evaluation needs eval_every, eval_episodes > 0");
  require(schedule.checkpoint_every >= 0, "config: schedule.checkpoint_every must be >= 0");
  require(feedback.budget >= 0 && feedback.per_round > 0 && feedback.interval > 0,
          "config: feedback needs budget >= 0, per_round > 0, interval > 0");
  require(feedback.oversampling >= 1 && feedback.segment > 0, "config: feedback.oversampling >= 1, segment > 0");
  require(!sac.hidden.empty() && sac.batch > 0 && sac.lr > 0 && sac.alpha_lr > 0, "config: bad sac settings");
  for (int h : sac.hidden) require(h > 0, "config: sac.hidden widths must be > 0");
  require(sac.discount > 0 && sac.discount <= 1 && sac.tau > 0 && sac.tau <= 1 && sac.target_update_every > 0,
          "config: sac.discount and sac.tau must lie in (0, 1], target_update_every > 0");
  require(reward.ensemble > 0 && !reward.hidden.empty() && reward.lr > 0 && reward.batch > 0,
          "config: bad reward settings");
  require(reward.pebble_epochs > 0 && reward.surf_update > 0 && reward.entropy_k > 0, "config: bad reward counts");
  require(reward.label_margin >= 0 && reward.label_margin < 0.5, "config: reward.label_margin must lie in [0, 0.5)");
  require(surf.threshold > 0.5 && surf.threshold < 1, "config: surf.threshold must lie in (0.5, 1)");
  require(surf.mu > 0 && surf.lambda >= 0 && surf.unlabelled_ratio >= 0, "config: bad surf weights");
  require(surf.window >= 0 && surf.crop >= 0 && surf.crop <= feedback.segment,
          "config: surf.window >= 0 and 0 <= surf.crop <= feedback.segment");
  require(feedback.pool > 0, "config: feedback.pool (episodes in the query pool) must be > 0");
  // Disagreement is a spread over members: with one member it is 0 for every candidate.
  require(!uses_disagreement(feedback.sampler) || reward.ensemble >= 2 || method == "sac",
          str("config: feedback.sampler = '", feedback.sampler, "' needs reward.ensemble >= 2 (got ",
              reward.ensemble, "); use uniform, entropy or kcenter"));
  require(qpa.crops > 0, "config: qpa.crops must be > 0");
  require(!qpa.augmentation || feedback.segment > 15,
          "config: qpa.augmentation needs feedback.segment > 15 (its crops are H-15 .. H-5 steps)");
  require(qpa.update > 0 && qpa.stop_accuracy >= 0 && qpa.stop_accuracy <= 1,
          "config: qpa.update must be > 0 and qpa.stop_accuracy in [0, 1] (0: no early stop)");
  require(qpa.omega > 0 && qpa.omega < 1, "config: qpa.omega must lie in (0, 1)");
  // SURF's TDA and QPA's augmentation both crop the labelled pairs: one of them, never both.
  require(!(qpa.augmentation && learner_method() == "surf" && surf.tda),
          "config: qpa.augmentation and surf.tda are both temporal crops of the labelled pairs; set one of them "
          "to false");
  require(rune.beta0 >= 0 && rune.decay >= 0 && rune.decay < 1, "config: rune.beta0 >= 0 and rune.decay in [0, 1)");
  require(!rune.bonus || method == "sac" || reward.ensemble >= 2,
          str("config: rune.bonus is the std over reward members: needs reward.ensemble >= 2 (got ", reward.ensemble,
              ")"));
  require(!rune.bonus || method != "sac", "config: rune.bonus needs a learnt reward (method pebble, surf or qpa)");
  require(!ppe.morse || method != "sac", "config: ppe.morse needs labelled pairs (method pebble, surf, qpa or ppe)");
  require(!ppe.ext || ppe.morse, "config: ppe.ext moves the actor up the Morse network's uncertainty: needs ppe.morse");
  require(!ppe.mdq || ppe.morse, "config: ppe.mdq scores segments with the Morse network: needs ppe.morse");
  require(!ppe.mdq_pool || ppe.mdq, "config: ppe.mdq_pool chooses where MDQ draws from: needs ppe.mdq");
  require(ppe.iterations > 0 && ppe.batch > 0 && ppe.uniform_actions > 0 && ppe.lr > 0 && ppe.lambda > 0,
          "config: ppe.iterations, ppe.batch, ppe.uniform_actions, ppe.lr and ppe.lambda must be > 0");
  require(!ppe.hidden.empty(), "config: ppe.hidden needs at least one layer");
  for (int h : ppe.hidden) require(h > 0, "config: ppe.hidden sizes must be > 0");
  require(ppe.epsilon > 0, "config: ppe.epsilon (EXT's KL bound) must be > 0");
  require(ppe.kappa >= 0 && ppe.kappa <= 1, "config: ppe.kappa (MDQ's share of uncovered pairs) must lie in [0, 1]");
  require(ppe.candidates >= 2, "config: ppe.candidates (candidate pairs per MDQ query) must be >= 2");
  validate_pixel_settings(*this);
}

ExperimentConfig load_experiment_config(const std::string& path, const std::string& preset_name,
                                        const std::vector<std::string>& overrides) {
  const YAML::Node file = load_yaml_file(path);
  const std::string preset = preset_name.empty() ? default_preset(path) : preset_name;
  const YAML::Node defaults = file["defaults"];
  require(defaults && defaults.IsMap(), str("config: '", path, "' has no 'defaults' mapping"));

  YAML::Node from_overrides(YAML::NodeType::Map);
  for (const auto& text : overrides)
    from_overrides = merged(from_overrides, override_node(text), defaults, "override", "");

  const std::string task =
      from_overrides["task"] ? from_overrides["task"].as<std::string>() : defaults["task"].as<std::string>();
  YAML::Node tasks = file["tasks"];
  require(tasks && tasks[task].IsDefined(), str("config: unknown task '", task, "' (no tasks.", task, " in ", path, ")"));
  YAML::Node presets = file["presets"];
  require(presets && presets[preset].IsDefined(), str("config: unknown preset '", preset, "'"));

  // A method preset (e.g. qpa) is a set of option values applied first, so tasks, presets and overrides refine it.
  const std::string method =
      from_overrides["method"] ? from_overrides["method"].as<std::string>() : defaults["method"].as<std::string>();
  require_known_method(method);
  YAML::Node resolved = YAML::Clone(defaults);
  if (method != "sac" && method != "pebble" && method != "surf") {
    YAML::Node methods = file["methods"];
    require(methods && methods[method].IsDefined(),
            str("config: method '", method, "' is a preset but ", path, " has no methods.", method));
    require(!methods[method]["method"].IsDefined(), str("config: methods.", method, " cannot set 'method'"));
    resolved = merged(resolved, methods[method], defaults, "methods." + method, "");
  }
  // A task block may refine method presets for that task (tasks.<task>.methods.<method>, e.g. QPA's Meta-world
  // reward path): applied right after the task's own values.
  YAML::Node task_block = YAML::Clone(tasks[task]);
  const YAML::Node task_methods = task_block.IsMap() ? task_block["methods"] : YAML::Node();
  if (task_methods) {
    require(task_methods.IsMap(), str("config: tasks.", task, ".methods must be a mapping of method presets"));
    for (const auto& item : task_methods) {
      const std::string name = item.first.as<std::string>();
      require_one_of(str("tasks.", task, ".methods"), name, {"qpa", "ppe"});
      require(!item.second["method"] && !item.second["task"],
              str("config: tasks.", task, ".methods.", name, " cannot set 'method' or 'task'"));
    }
    task_block.remove("methods");
  }
  resolved = merged(resolved, task_block, defaults, "tasks." + task, "");
  if (task_methods && task_methods[method])
    resolved = merged(resolved, task_methods[method], defaults, str("tasks.", task, ".methods.", method), "");
  const YAML::Node chosen = from_overrides["observation"] ? from_overrides["observation"] : defaults["observation"];
  resolved = apply_observation_sections(resolved, file, chosen ? chosen.as<std::string>() : "states", task, method,
                                        path,
      [&](const YAML::Node& b, const YAML::Node& o, const std::string& w) { return merged(b, o, defaults, w, ""); });
  resolved = merged(resolved, presets[preset], defaults, "presets." + preset, "");
  resolved = merged(resolved, from_overrides, defaults, "override", "");
  ExperimentConfig config = read_config(resolved);
  config.preset = preset;
  config.validate();
  return config;
}

namespace {
ExperimentConfig parse_resolved_config(const YAML::Node& file, const std::string& source);
}

ExperimentConfig load_resolved_config(const std::string& path) {
  return parse_resolved_config(load_yaml_file(path), "'" + path + "'");
}

ExperimentConfig parse_resolved_config_text(const std::string& yaml_text, const std::string& source) {
  YAML::Node file;
  try {
    file = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(str("config: ", source, " is not valid yaml: ", e.what()));
  }
  return parse_resolved_config(file, source);
}

namespace {
ExperimentConfig parse_resolved_config(const YAML::Node& file, const std::string& source) {
  require(file.IsMap(), str("config: ", source, " is not a run's resolved configuration"));
  YAML::Node body(YAML::NodeType::Map);
  std::string preset;
  for (const auto& item : file) {
    const std::string key = item.first.as<std::string>();
    if (key == "commit" || key == "run_folder") continue;  // metadata of the run, not configuration
    if (key == "preset") {
      preset = item.second.as<std::string>();
      continue;
    }
    body[key] = item.second;
  }
  ExperimentConfig config = read_config(body);
  config.preset = preset;
  config.validate();
  return config;
}
}  // namespace

ExperimentConfig with_overrides(const ExperimentConfig& config, const std::vector<std::string>& overrides) {
  YAML::Node root = YAML::Load(config.to_yaml());
  root.remove("preset");
  for (const auto& text : overrides) root = merged(root, override_node(text), root, "override", "");
  ExperimentConfig out = read_config(root);
  out.preset = config.preset;
  // A method preset's values come from experiment.yaml's methods table, which a resolved configuration does
  // not carry: switching to one here would keep the old option values under the new name.
  require(out.method == config.method || out.method == out.learner_method(),
          str("config: method '", out.method, "' is a preset of options (experiment.yaml methods.", out.method,
              "); set its options instead (docs/beyond_surf.md)"));
  out.validate();
  return out;
}

namespace {
// The entries of `values` at the paths `mask` also has (mappings recursively); e.g. the preset's values of the
// keys a method preset sets.
YAML::Node masked(const YAML::Node& values, const YAML::Node& mask) {
  YAML::Node out(YAML::NodeType::Map);
  if (!values || !values.IsMap() || !mask || !mask.IsMap()) return out;
  for (const auto& item : values) {
    const std::string key = item.first.as<std::string>();
    if (!mask[key]) continue;
    if (item.second.IsMap() && mask[key].IsMap()) {
      const YAML::Node inner = masked(item.second, mask[key]);
      if (inner.size() > 0) out[key] = inner;
    } else {
      out[key] = item.second;
    }
  }
  return out;
}
}  // namespace

ExperimentConfig with_method_preset(const ExperimentConfig& config, const std::string& method,
                                    const std::string& path) {
  require_one_of("method preset", method, {"qpa", "ppe"});
  const YAML::Node file = load_yaml_file(path);
  const YAML::Node methods = file["methods"];
  require(methods && methods[method].IsDefined(), str("config: ", path, " has no methods.", method));
  YAML::Node root = YAML::Load(config.to_yaml());
  root.remove("preset");
  root = merged(root, methods[method], root, "methods." + method, "");
  const YAML::Node tasks = file["tasks"];
  const YAML::Node task_block = tasks && tasks.IsMap() ? tasks[config.task] : YAML::Node();
  // A run's task block comes after its method preset too: it keeps its values for the keys both set.
  if (task_block && task_block.IsMap())
    root = merged(root, masked(task_block, methods[method]), root, "tasks." + config.task, "");
  const YAML::Node task_method = task_block && task_block.IsMap() && task_block["methods"]
                                     ? task_block["methods"][method] : YAML::Node();
  if (task_method) root = merged(root, task_method, root, str("tasks.", config.task, ".methods.", method), "");
  // A run's preset comes after its method preset: the config's preset keeps its values for the keys both set
  // (e.g. smoke's qpa.update).
  const YAML::Node presets = file["presets"];
  const YAML::Node preset = presets && presets.IsMap() && !config.preset.empty() ? presets[config.preset] : YAML::Node();
  if (preset) {
    root = merged(root, masked(preset, methods[method]), root, "presets." + config.preset, "");
    if (task_method) root = merged(root, masked(preset, task_method), root, "presets." + config.preset, "");
  }
  root["method"] = method;
  ExperimentConfig out = read_config(root);
  out.preset = config.preset;
  out.validate();
  return out;
}

std::string default_experiment_config_path() {
  if (const char* env = std::getenv("SURF_CONFIG"); env && *env) return env;
  return SURF_CONFIG_DEFAULT;
}

}  // namespace surf
