#include "tasks/metaworld_reward.h"

#include <algorithm>
#include <cmath>

#include "surf/tasks/tolerance.h"

namespace surf {

double long_tail(double x, double lo, double hi, double margin) {
  return tolerance(x, lo, hi, margin, ToleranceSigmoid::kLongTail, 0.1);
}

double hamacher(double a, double b) {
  const double denominator = a + b - a * b;
  return denominator > 0.0 ? a * b / denominator : 0.0;
}

double gripper_caging_reward(const CagingInputs& in) {
  // y: each pad within [r_obj, t_pad] of the object; margins from the pads' distance to the start position.
  auto pad_term = [&](const Eigen::Vector3d& pad) {
    const double distance = std::fabs(pad.y() - in.object.y());
    const double margin = std::fabs(std::fabs(pad.y() - in.object_init.y()) - in.pad_success_thresh);
    return long_tail(distance, in.object_reach_radius, in.pad_success_thresh, margin);
  };
  const double caging_y = hamacher(pad_term(in.left_pad), pad_term(in.right_pad));
  // xz: the TCP over the object, margin from the start distance.
  const Eigen::Vector2d tcp_xz(in.tcp.x(), in.tcp.z()), obj_xz(in.object.x(), in.object.z());
  const Eigen::Vector2d obj0_xz(in.object_init.x(), in.object_init.z()), tcp0_xz(in.tcp_init.x(), in.tcp_init.z());
  const double xz_margin = (obj0_xz - tcp0_xz).norm() - in.xz_thresh;
  const double caging_xz = long_tail((tcp_xz - obj_xz).norm(), 0.0, in.xz_thresh, std::max(xz_margin, 0.0));
  const double gripped = std::clamp(in.grip_action, 0.0, 1.0);
  const double caging = hamacher(caging_y, caging_xz);
  const double gripping = caging > 0.97 ? gripped : 0.0;
  double reward = hamacher(caging, gripping);
  if (in.high_density) reward = (reward + caging) / 2.0;
  return reward;
}

}  // namespace surf
