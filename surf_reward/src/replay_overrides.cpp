#include "replay_overrides.h"

#include <stdexcept>

namespace surf_reward {

void check_config_overrides(const std::vector<std::string>& overrides, bool replay) {
  if (overrides.empty()) return;
  if (!replay)
    throw std::invalid_argument(
        "~config_overrides is for replays only: a live run's reward_node follows the agent's configuration");
  for (const auto& entry : overrides) {
    const auto eq = entry.find('=');
    if (eq == std::string::npos || eq == 0)
      throw std::invalid_argument("~config_overrides: '" + entry + "' is not dotted.key=value");
    const std::string key = entry.substr(0, eq);
    if (key == "task")
      throw std::invalid_argument("~config_overrides: 'task' cannot change in a replay (the bag's transitions are "
                                  "of its task)");
    if (key.rfind("feedback.teacher", 0) == 0)
      throw std::invalid_argument("~config_overrides: '" + key + "' cannot change in a replay (the teacher node "
                                  "reads the recorded /surf/config)");
  }
}

}  // namespace surf_reward
