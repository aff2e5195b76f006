// Meta-world door-open-v2 (spec/metaworld-figures.md §4.2): swing the cabinet door open by its handle.
#include <algorithm>
#include <cmath>

#include "surf/common/check.h"
#include "tasks/metaworld_reward.h"
#include "tasks/metaworld_tasks.h"

namespace surf {
namespace {

class DoorOpenTask : public MetaworldTask {
 public:
  explicit DoorOpenTask(const MetaworldOptions& options)
      : MetaworldTask("mw-door-open", "mw_door_open.xml", {0.0, 0.6, 0.2}, "door", options) {
    const int id = mj_name2id(model(), mjOBJ_GEOM, "handle");
    require(id >= 0, "mw-door-open: the model has no geom 'handle'");
    handle_geom_ = id;
    hinge_qpos_ = joint_qpos_adr("doorjoint");
    hinge_dof_ = joint_dof_adr("doorjoint");
    finish_construction();
  }

  Eigen::Vector3d handle() const {
    const mjtNum* p = data()->geom_xpos + 3 * handle_geom_;
    return {p[0], p[1], p[2]};
  }

  // f[4:7] handle position; f[7:11] its orientation in scipy's order (x, y, z, w), w >= 0.
  Eigen::Matrix<double, 14, 1> object_frame() const override {
    Eigen::Matrix<double, 14, 1> f = Eigen::Matrix<double, 14, 1>::Zero();
    f.head<3>() = handle();
    mjtNum quat[4];
    mju_mat2Quat(quat, data()->geom_xmat + 9 * handle_geom_);
    const double sign = quat[0] < 0.0 ? -1.0 : 1.0;
    f[3] = sign * quat[1];
    f[4] = sign * quat[2];
    f[5] = sign * quat[3];
    f[6] = sign * quat[0];
    return f;
  }

 protected:
  void place_objects(Rng& rng) override {
    const Eigen::Vector3d door(rng.uniform(0.0, 0.1), rng.uniform(0.85, 0.95), 0.15);
    set_placement(door);
    set_user_vec(mw_userdata::kObjInit, door);
    set_user_vec(mw_userdata::kTarget, door + Eigen::Vector3d(-0.3, -0.45, 0.0));
    data()->qpos[hinge_qpos_] = 0.0;
    data()->qvel[hinge_dof_] = 0.0;
  }

  double compute_reward() const override {
    const Eigen::Vector3d h = hand(), knob = handle();
    const double theta = data()->qpos[hinge_qpos_];
    const double grab = (std::clamp(last_grip_action(), -1.0, 1.0) + 1.0) / 2.0;
    // Above the handle's floor: a log-shaped ceiling the hand must stay over while far from the handle.
    const Eigen::Vector3d aim = knob - Eigen::Vector3d(0.05, 0.0, 0.0);
    const double radius = (h.head<2>() - aim.head<2>()).norm();
    const double floor = radius <= 0.12 ? 0.0 : 0.04 * std::log(radius - 0.12) + 0.4;
    const double above = h.z() >= floor ? 1.0 : long_tail(floor - h.z(), 0.0, 0.01, floor / 2.0);
    const double in_place = long_tail((h - knob - Eigen::Vector3d(0.0, 0.03, -0.01)).norm(), 0.0, 0.06, 0.5);
    const double ready = hamacher(above, in_place);
    const double opened =
        0.2 * (theta < -M_PI / 90.0 ? 1.0 : 0.0) + 0.8 * long_tail(2.0 * M_PI / 3.0 + theta, 0.0, 0.5, M_PI / 3.0);
    const double reward = 2.0 * hamacher(ready, grab) + 8.0 * opened;
    return compute_success() ? 10.0 : reward;
  }

  bool compute_success() const override { return std::fabs(handle().x() - target_pos().x()) <= 0.08; }

 private:
  int handle_geom_ = -1, hinge_qpos_ = -1, hinge_dof_ = -1;
};

}  // namespace

std::unique_ptr<MetaworldTask> make_mw_door_open(const MetaworldOptions& options) {
  return std::make_unique<DoorOpenTask>(options);
}

}  // namespace surf
