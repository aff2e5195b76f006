#include "tasks/task_registry.h"

#include <cstdio>
#include <cstdlib>
#include <map>
#include <stdexcept>

#include "surf/common/check.h"

namespace surf {
namespace {

// A function-local static: registrations run during static initialisation, in any order.
std::map<std::string, TaskFactory>& registry() {
  static std::map<std::string, TaskFactory> factories;
  return factories;
}

std::string joined(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& name : names) out += (out.empty() ? "" : ", ") + name;
  return out;
}

}  // namespace

TaskRegistration::TaskRegistration(const std::string& name, TaskFactory factory) {
  if (!registry().emplace(name, std::move(factory)).second) {
    std::fprintf(stderr, "surf_tasks: task '%s' registered twice\n", name.c_str());
    std::abort();
  }
}

std::vector<std::string> task_names() {
  std::vector<std::string> names;
  for (const auto& entry : registry()) names.push_back(entry.first);
  return names;  // std::map keeps them sorted
}

std::unique_ptr<Task> make_task(const std::string& name) {
  const auto found = registry().find(name);
  require(found != registry().end(), str("unknown task '", name, "'; known tasks: ", joined(task_names())));
  return found->second();
}

const ObsBlock& TaskSpec::block(const std::string& block_name) const {
  for (const auto& b : obs_blocks)
    if (b.name == block_name) return b;
  std::vector<std::string> names;
  for (const auto& b : obs_blocks) names.push_back(b.name);
  throw std::invalid_argument(
      str("task '", name, "' has no observation block '", block_name, "'; blocks: ", joined(names)));
}

}  // namespace surf
