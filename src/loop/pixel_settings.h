// Private to the loop module: the `observation` key and the `pixels` section of a configuration (read, checked,
// written), kept apart from experiment_config.cpp so that file stays one concept.
#pragma once

#include <yaml-cpp/yaml.h>

#include <functional>
#include <string>

#include "surf/loop/experiment_config.h"

namespace surf {

// Reads `observation` and `pixels` from `root` into `config` and removes them from `root`. A resolved
// configuration written before pixel runs existed has neither: it reads as observation = states with the
// struct's pixel defaults. Unknown or mistyped pixel keys are errors naming them.
void take_pixel_settings(YAML::Node& root, ExperimentConfig& config);
// Throws std::invalid_argument naming the first bad pixel value, and refuses with observation = pixels the
// methods that have no pixel version (qpa, ppe) and the options the pixel PEBBLE / SURF loops do not implement.
void validate_pixel_settings(const ExperimentConfig& config);
// Applies observations.<observation> of the experiment file `file` (minus its `methods` and `tasks` maps), then
// its methods.<method> entry, then its tasks.<task> entry, onto `resolved` with `merge` (which checks keys
// against the defaults); observation = states applies nothing. Throws std::invalid_argument when the file has
// no such section.
using YamlMerge = std::function<YAML::Node(const YAML::Node& base, const YAML::Node& overlay, const std::string& where)>;
YAML::Node apply_observation_sections(const YAML::Node& resolved, const YAML::Node& file,
                                      const std::string& observation, const std::string& task,
                                      const std::string& method, const std::string& path,
                                      const YamlMerge& merge);
// Writes `observation` and the `pixels` map into an open map of `out`.
void emit_pixel_settings(YAML::Emitter& out, const ExperimentConfig& config);

}  // namespace surf
