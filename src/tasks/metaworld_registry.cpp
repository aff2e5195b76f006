// The six Meta-world tasks under their project names (mw-<meta-world name without -v2>).
#include <functional>
#include <map>

#include "surf/common/check.h"
#include "tasks/metaworld_tasks.h"
#include "tasks/task_registry.h"

namespace surf {
namespace {

using MetaworldFactory = std::function<std::unique_ptr<MetaworldTask>(const MetaworldOptions&)>;

const std::map<std::string, MetaworldFactory>& metaworld_factories() {
  static const std::map<std::string, MetaworldFactory> factories = {
      {"mw-window-open", make_mw_window_open}, {"mw-door-open", make_mw_door_open},
      {"mw-button-press", make_mw_button_press}, {"mw-drawer-open", make_mw_drawer_open},
      {"mw-sweep-into", make_mw_sweep_into}, {"mw-hammer", make_mw_hammer},
  };
  return factories;
}

TaskFactory default_options(const std::string& name) {
  return [name] { return make_metaworld_task(name); };
}

const TaskRegistration kWindowOpen("mw-window-open", default_options("mw-window-open"));
const TaskRegistration kDoorOpen("mw-door-open", default_options("mw-door-open"));
const TaskRegistration kButtonPress("mw-button-press", default_options("mw-button-press"));
const TaskRegistration kDrawerOpen("mw-drawer-open", default_options("mw-drawer-open"));
const TaskRegistration kSweepInto("mw-sweep-into", default_options("mw-sweep-into"));
const TaskRegistration kHammer("mw-hammer", default_options("mw-hammer"));

}  // namespace

std::unique_ptr<MetaworldTask> make_metaworld_task(const std::string& name, const MetaworldOptions& options) {
  const auto found = metaworld_factories().find(name);
  require(found != metaworld_factories().end(), str("unknown Meta-world task '", name, "'"));
  return found->second(options);
}

}  // namespace surf
