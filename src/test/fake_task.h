// A Task with no simulation behind it, for tests of what needs a real (MuJoCo) task: every call returns empty
// values, so the code under test must notice that nothing is there.
#pragma once

#include <string>

#include "surf/tasks/task.h"

namespace surf {

class EmptyTask : public Task {
 public:
  explicit EmptyTask(const std::string& name) { spec_.name = name; }
  const TaskSpec& spec() const override { return spec_; }
  Eigen::VectorXd reset(uint64_t) override { return {}; }
  StepResult step(const Eigen::Ref<const Eigen::VectorXd>&) override { return {}; }
  Eigen::VectorXd observation() const override { return {}; }
  SimState save_state() const override { return {}; }
  void restore_state(const SimState&) override {}
  int episode_step() const override { return 0; }
  bool episode_over() const override { return false; }

 private:
  TaskSpec spec_;
};

}  // namespace surf
