// Which configuration changes reward_node accepts (~config_overrides, from `replay.launch set:=...`): only a replay
// may train with other settings than the recorded run's, and never with another task (the bag's transitions are of
// the recorded one) or other teacher settings (the teacher node reads the recorded /surf/config, so the labels would
// not follow them).
#pragma once

#include <string>
#include <vector>

namespace surf_reward {

// Throws std::invalid_argument naming the offending entry: any override outside a replay, an entry that is not
// "dotted.key=value", the key `task` or any `feedback.teacher*` key. The values are checked later, by
// surf::with_overrides.
void check_config_overrides(const std::vector<std::string>& overrides, bool replay);

}  // namespace surf_reward
