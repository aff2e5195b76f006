// Method names: a run's configuration names its learner through its method, so a resolved config.yaml (which
// does not carry the yaml's methods table) still says whether it ran PEBBLE's or SURF's reward learning.
#include "loop/method_names.h"

#include <algorithm>
#include <stdexcept>
#include <vector>

#include "surf/common/check.h"
#include "surf/loop/experiment_config.h"

namespace surf {

const std::vector<std::string>& known_methods() {
  static const std::vector<std::string> methods = {"sac", "pebble", "surf", "qpa", "ppe"};
  return methods;
}

bool is_method_preset_name(const std::string& method) {
  if (method == "qpa" || method == "ppe") return true;
  for (const std::string base : {"surf_", "pebble_"}) {
    if (method.size() <= base.size() || method.compare(0, base.size(), base) != 0) continue;
    return std::all_of(method.begin() + static_cast<std::ptrdiff_t>(base.size()), method.end(),
                       [](char ch) { return (ch >= 'a' && ch <= 'z') || (ch >= '0' && ch <= '9') || ch == '_'; });
  }
  return false;
}

std::string ExperimentConfig::learner_method() const {
  if (method == "qpa" || method == "ppe") return "pebble";
  if (is_method_preset_name(method)) return method.substr(0, method.find('_'));  // surf_qpa -> surf
  return method;
}

void require_known_method(const std::string& method) {
  const std::vector<std::string>& known = known_methods();
  if (std::find(known.begin(), known.end(), method) != known.end() || is_method_preset_name(method)) return;
  throw std::invalid_argument(str("config: method = '", method, "' is not one of: sac, pebble, surf, qpa, ppe, "
                                  "nor a preset named surf_<name> / pebble_<name> (experiment.yaml methods)"));
}

}  // namespace surf
