#include "surf/tasks/task.h"

#include <stdexcept>

#include "surf/common/check.h"

namespace surf {

// Tasks that are not rigid-body simulations have no poses to give; MujocoTask overrides this.
std::vector<BodyPose> Task::body_poses() const {
  throw std::logic_error(str("task '", spec().name, "' has no bodies to report poses of"));
}

void Task::start_step(const Eigen::Ref<const Eigen::VectorXd>& action) {
  if (step_started_) throw std::logic_error(str("task '", spec().name, "': start_step() twice without finish_step()"));
  started_action_ = action;
  step_started_ = true;
}

StepResult Task::finish_step() {
  if (!step_started_) throw std::logic_error(str("task '", spec().name, "': finish_step() without start_step()"));
  step_started_ = false;
  return step(started_action_);
}

}  // namespace surf
