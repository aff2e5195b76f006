// Internal: constructors of the six Meta-world tasks, for the registry and for tests that need options.
#pragma once

#include <memory>

#include "tasks/metaworld_task.h"

namespace surf {

std::unique_ptr<MetaworldTask> make_mw_window_open(const MetaworldOptions& options);
std::unique_ptr<MetaworldTask> make_mw_door_open(const MetaworldOptions& options);
std::unique_ptr<MetaworldTask> make_mw_button_press(const MetaworldOptions& options);
std::unique_ptr<MetaworldTask> make_mw_drawer_open(const MetaworldOptions& options);
std::unique_ptr<MetaworldTask> make_mw_sweep_into(const MetaworldOptions& options);
std::unique_ptr<MetaworldTask> make_mw_hammer(const MetaworldOptions& options);

}  // namespace surf
