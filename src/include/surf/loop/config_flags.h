// The experiment settings that have a command-line flag (surf_run) and a launch argument (experiment.launch,
// read by agent_node / experiment_driver as a private parameter of the same name), each mapped to its config
// key once, here. Everything else is reached with --set key=value / set:='key=value ...'.
#pragma once

#include <string>
#include <vector>

namespace surf {

struct ConfigFlag {
  std::string flag;   // surf_run's flag, e.g. "--per-round"
  std::string param;  // the launch argument and node parameter, e.g. "per_round"
  std::string key;    // the config key, e.g. "feedback.per_round"
  std::string help;   // one line for --help
};

const std::vector<ConfigFlag>& config_flags();

// "key=value" overrides from a space-separated list (the launch argument set:='a.b=1 c=2'); empty -> none.
std::vector<std::string> split_overrides(const std::string& text);

// The preset a run uses when none is named: `default_preset` at the top of the experiment yaml at `path`.
std::string default_preset(const std::string& path);

}  // namespace surf
