// What a method name says (loop-internal): the bases, the papers' presets and the surf_<name> / pebble_<name>
// presets of the yaml's methods table (surf/loop/experiment_config.h: known_methods, is_method_preset_name).
#pragma once

#include <string>

namespace surf {

// Throws std::invalid_argument naming the method and what a method may be.
void require_known_method(const std::string& method);

}  // namespace surf
