// Internal: how task implementations make themselves known to make_task() / task_names() without the
// factory having to know every file. A task source registers at load time of the library:
//   const TaskRegistration kWalkerWalk("walker-walk", [] { return std::make_unique<WalkerTask>(1.0); });
#pragma once

#include <functional>
#include <memory>
#include <string>

#include "surf/tasks/task.h"

namespace surf {

using TaskFactory = std::function<std::unique_ptr<Task>()>;

// Registers `factory` under `name` (static objects in the tasks library's sources). A duplicate name aborts
// loading with a message: it is a programming error that no caller can handle.
struct TaskRegistration {
  TaskRegistration(const std::string& name, TaskFactory factory);
};

}  // namespace surf
