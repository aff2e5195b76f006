#include "surf/tasks/task.h"

#include <stdexcept>

#include "surf/common/check.h"

namespace surf {

// Tasks that are not rigid-body simulations have no poses to give; MujocoTask overrides this.
std::vector<BodyPose> Task::body_poses() const {
  throw std::logic_error(str("task '", spec().name, "' has no bodies to report poses of"));
}

}  // namespace surf
