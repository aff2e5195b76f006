#include "surf/loop/config_flags.h"

#include <yaml-cpp/yaml.h>

#include <sstream>

#include "surf/common/check.h"

namespace surf {

const std::vector<ConfigFlag>& config_flags() {
  static const std::vector<ConfigFlag> flags = {
      {"--task", "task", "task",
       "walker-stand|walker-walk|walker-run|cheetah-run|quadruped-walk|quadruped-run|mw-window-open|mw-door-open|"
       "mw-button-press|mw-drawer-open|mw-sweep-into|mw-hammer"},
      {"--method", "method", "method",
       "sac (true reward) | pebble | surf | qpa | ppe | surf_qpa | surf_ppe | pebble_qpa_nostop | pebble_ppe_nostop | "
       "pebble_qpa_gap "
       "(presets: the yaml's methods table)"},
      {"--budget", "budget", "feedback.budget", "total queries over the run"},
      {"--per-round", "per_round", "feedback.per_round", "queries per feedback round"},
      {"--interval", "interval", "feedback.interval", "environment steps between feedback rounds"},
      {"--steps", "steps", "steps", "environment steps"},
      {"--seed", "seed", "seed", "run seed"},
      {"--precision", "precision", "precision", "auto | fp32 | bf16"},
      {"--observation", "observation", "observation", "states | pixels (DrQ-v2 from 84x84 renders; methods sac, pebble, surf and qpa)"},
      {"--teacher", "teacher_preset", "feedback.teacher", "B-Pref teacher: oracle|noisy|myopic|mistake|skip|equal"},
  };
  return flags;
}

std::vector<std::string> split_overrides(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string item; in >> item;) {
    require(item.find('=') != std::string::npos && item.front() != '=',
            str("setting '", item, "' is not of the form key=value"));
    out.push_back(item);
  }
  return out;
}

std::string default_preset(const std::string& path) {
  YAML::Node file;
  try {
    file = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(str("config: cannot read '", path, "': ", e.what()));
  }
  require(file["default_preset"] && file["default_preset"].IsScalar(),
          str("config: '", path, "' has no top-level default_preset"));
  return file["default_preset"].as<std::string>();
}

}  // namespace surf
