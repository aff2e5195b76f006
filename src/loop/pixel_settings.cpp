#include "loop/pixel_settings.h"

#include <functional>
#include <set>

#include "surf/common/check.h"
#include "surf/nn/precision.h"

namespace surf {
namespace {

// Each pixel key with how it is read and written, so the three functions cannot drift apart.
struct PixelKey {
  const char* name;
  std::function<void(const YAML::Node&, PixelSettings&)> read;
  std::function<void(YAML::Emitter&, const PixelSettings&)> write;
  bool optional = false;  // may be missing (keys added after pixel runs existed: the struct's default)
};

template <typename T>
PixelKey key(const char* name, T PixelSettings::*field, bool optional = false) {
  return {name, [field](const YAML::Node& n, PixelSettings& p) { p.*field = n.as<T>(); },
          [field](YAML::Emitter& out, const PixelSettings& p) { out << p.*field; }, optional};
}

const std::vector<PixelKey>& pixel_keys() {
  static const std::vector<PixelKey> keys = {
      key("size", &PixelSettings::size),
      key("action_repeat", &PixelSettings::action_repeat),
      key("frame_stack", &PixelSettings::frame_stack),
      key("camera", &PixelSettings::camera),
      key("filters", &PixelSettings::filters),
      key("feature_dim", &PixelSettings::feature_dim),
      key("hidden", &PixelSettings::hidden),
      key("lr", &PixelSettings::lr),
      key("batch", &PixelSettings::batch),
      key("n_step", &PixelSettings::n_step),
      key("discount", &PixelSettings::discount),
      key("tau", &PixelSettings::tau),
      key("update_every", &PixelSettings::update_every),
      key("shift_pad", &PixelSettings::shift_pad),
      key("std_init", &PixelSettings::std_init),
      key("std_final", &PixelSettings::std_final),
      key("std_duration", &PixelSettings::std_duration),
      key("stddev_clip", &PixelSettings::stddev_clip),
      key("replay_capacity", &PixelSettings::replay_capacity),
      key("labelled_capacity", &PixelSettings::labelled_capacity, /*optional=*/true),
      key("unlabelled_capacity", &PixelSettings::unlabelled_capacity, /*optional=*/true),
      key("reward_pass_pairs", &PixelSettings::reward_pass_pairs, /*optional=*/true),
      key("reward_precision", &PixelSettings::reward_precision, /*optional=*/true),
  };
  return keys;
}

}  // namespace

void take_pixel_settings(YAML::Node& root, ExperimentConfig& config) {
  config.observation = "states";
  config.pixels = PixelSettings();
  if (root["observation"].IsDefined()) {
    try {
      config.observation = root["observation"].as<std::string>();
    } catch (const YAML::Exception&) {
      throw std::invalid_argument("config: 'observation' has the wrong type");
    }
    root.remove("observation");
  }
  if (!root["pixels"].IsDefined()) return;
  const YAML::Node pixels = root["pixels"];
  require(pixels.IsMap(), "config: 'pixels' must be a mapping");
  std::set<std::string> known;
  for (const PixelKey& k : pixel_keys()) {
    known.insert(k.name);
    const YAML::Node value = pixels[k.name];
    if (!value.IsDefined() && k.optional) continue;
    require(value.IsDefined(), str("config: missing key 'pixels.", k.name, "'"));
    try {
      k.read(value, config.pixels);
    } catch (const YAML::Exception&) {
      throw std::invalid_argument(str("config: 'pixels.", k.name, "' has the wrong type"));
    }
  }
  for (const auto& item : pixels) {
    const std::string name = item.first.as<std::string>();
    require(known.count(name) > 0, str("config: key 'pixels.", name, "' is not used by this version"));
  }
  root.remove("pixels");
}

YAML::Node apply_observation_sections(const YAML::Node& resolved, const YAML::Node& file,
                                      const std::string& observation, const std::string& task,
                                      const std::string& method, const std::string& path,
                                      const YamlMerge& merge) {
  if (observation == "states") return resolved;
  const std::string where = "observations." + observation;
  const YAML::Node all = file["observations"];
  require(all && all.IsMap() && all[observation] && all[observation].IsMap(),
          str("config: observation '", observation, "' has no ", where, " in ", path));
  YAML::Node section = YAML::Clone(all[observation]);
  YAML::Node per_task, per_method;
  if (section["tasks"] && section["tasks"][task]) per_task = YAML::Clone(section["tasks"][task]);
  if (section["methods"]) {
    require(section["methods"].IsMap(), str("config: ", where, ".methods must be a mapping"));
    for (const auto& item : section["methods"]) {
      const std::string name = item.first.as<std::string>();
      require(name == "sac" || name == "pebble" || name == "surf" || name == "qpa",
              str("config: ", where, ".methods.", name, " is not one of: sac, pebble, surf, qpa"));
    }
    if (section["methods"][method]) per_method = YAML::Clone(section["methods"][method]);
  }
  section.remove("tasks");
  section.remove("methods");
  YAML::Node out = merge(resolved, section, where);
  if (per_method && !per_method.IsNull()) out = merge(out, per_method, where + ".methods." + method);
  if (per_task && !per_task.IsNull()) out = merge(out, per_task, where + ".tasks." + task);
  return out;
}

void validate_pixel_settings(const ExperimentConfig& c) {
  require(c.observation == "states" || c.observation == "pixels",
          str("config: observation = '", c.observation, "' is not one of: states, pixels"));
  const PixelSettings& p = c.pixels;
  require(p.size >= 16 && p.size <= 4096, "config: pixels.size must lie in [16, 4096]");
  require(p.action_repeat >= 1 && p.frame_stack >= 1, "config: pixels.action_repeat and frame_stack must be >= 1");
  require(p.filters >= 1 && p.feature_dim >= 1 && p.hidden >= 1,
          "config: pixels.filters, feature_dim and hidden must be >= 1");
  require(p.lr > 0 && p.batch >= 1 && p.n_step >= 1 && p.update_every >= 1 && p.shift_pad >= 0,
          "config: pixels.lr > 0, batch, n_step, update_every >= 1 and shift_pad >= 0");
  require(p.discount > 0 && p.discount <= 1 && p.tau > 0 && p.tau <= 1,
          "config: pixels.discount and pixels.tau must lie in (0, 1]");
  require(p.std_init >= 0 && p.std_final >= 0 && p.std_duration >= 1 && p.stddev_clip > 0,
          "config: pixels.std_init, std_final >= 0, std_duration >= 1, stddev_clip > 0");
  require(p.replay_capacity >= 1, "config: pixels.replay_capacity must be >= 1");
  require(!c.pixels_run() || c.precision != "bf16" || nn::cpu_supports_bf16(),
          "config: precision bf16 for a pixel run needs a CPU with AVX512-BF16 (this one has none): set precision "
          "to fp32 or auto");
  require(!c.pixels_run() || c.method == "sac" || c.method == "pebble" || c.method == "surf" || c.method == "qpa",
          str("config: observation = pixels with method '", c.method, "': ",
              c.method == "ppe" ? "its components (PPE's Morse net, EXT and MDQ) have no pixel version"
                                : "it has no pixel version",
              "; pixel runs take method sac (DrQ-v2 with the true reward), pebble, surf or qpa (docs/pixels.md)"));
  if (c.pixels_run() && c.method != "sac") {  // what the pixel loops implement
    require(c.pixels.reward_pass_pairs >= 1,
            str("config: pixels.reward_pass_pairs must be >= 1, got ", c.pixels.reward_pass_pairs));
    require(c.pixels.reward_precision == "fp32" || c.pixels.reward_precision == "bf16",
            str("config: pixels.reward_precision = '", c.pixels.reward_precision, "' is not one of: fp32, bf16"));
    require(c.pixels.reward_precision != "bf16" || nn::cpu_supports_bf16(),
            "config: pixels.reward_precision bf16 needs a CPU with AVX512-BF16 (this one has none): set it to fp32");
    const std::string m = c.method == "surf" ? "pixel SURF" : c.method == "qpa" ? "pixel QPA" : "pixel PEBBLE";
    require(c.schedule.unsup_steps == 0, str("config: ", m, " has no unsupervised pre-training: set "
                                             "schedule.unsup_steps=0"));
    require(c.feedback.sampler == "uniform", str("config: ", m, " samples queries uniformly: set "
                                                 "feedback.sampler=uniform"));
    require(!c.rune.bonus && !c.ppe.morse && !c.ppe.ext && !c.ppe.mdq,
            str("config: ", m, " takes neither rune.bonus nor ppe.* (no pixel version)"));
    require(!c.qpa.schedule, str("config: ", m, " trains with PEBBLE-pixel's passes or SURF-pixel's iterations, "
                                 "not QPA's schedule: set qpa.schedule=false"));
    require(!c.qpa.augmentation || c.method != "surf",
            "config: pixel SURF crops its pairs itself (surf.tda); qpa.augmentation applies to a PEBBLE-pixel base "
            "(method pebble or qpa) only");
    require(!c.qpa.augmentation || c.feedback.segment > 15,
            "config: qpa.augmentation from pixels needs feedback.segment > 15 (crops of H-15 .. H-5 steps)");
  }
  if (c.pixels_run() && c.method == "surf") {
    require(c.surf.augmentation == "none", "config: pixel SURF has no state augmentation (S: img_shift 0): set "
                                           "surf.augmentation=none");
    require(c.surf.window >= 0 && c.surf.crop >= 0 && c.surf.crop <= 2 * c.surf.window &&
                c.surf.crop < c.feedback.segment,
            "config: pixel SURF needs 0 <= surf.crop <= 2 * surf.window and surf.crop < feedback.segment");
    require(c.surf.mu * c.reward.batch >= 0.5, "config: pixel SURF needs surf.mu * reward.batch >= 1 unlabelled pair");
    require(c.reward.surf_update >= 1, "config: pixel SURF needs reward.surf_update >= 1");
    require(c.pixels.labelled_capacity >= 1 && c.pixels.unlabelled_capacity >= 1,
            "config: pixels.labelled_capacity and unlabelled_capacity must be >= 1");
  }
}

void emit_pixel_settings(YAML::Emitter& out, const ExperimentConfig& c) {
  out << YAML::Key << "observation" << YAML::Value << c.observation;
  out << YAML::Key << "pixels" << YAML::Value << YAML::BeginMap;
  for (const PixelKey& k : pixel_keys()) {
    out << YAML::Key << k.name << YAML::Value;
    k.write(out, c.pixels);
  }
  out << YAML::EndMap;
}

}  // namespace surf
