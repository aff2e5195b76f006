// Meta-world button-press-v2 (spec/metaworld-figures.md §4.3): press a horizontal button along +y.
#include <algorithm>
#include <cmath>

#include "tasks/metaworld_reward.h"
#include "tasks/metaworld_tasks.h"

namespace surf {
namespace {

constexpr double kPressDistance = 0.0935;  // D0 = |target_y - buttonStart_y| at rest

class ButtonPressTask : public MetaworldTask {
 public:
  explicit ButtonPressTask(const MetaworldOptions& options)
      : MetaworldTask("mw-button-press", "mw_button_press.xml", {0.0, 0.4, 0.2}, "box", options) {
    button_body_ = body_id("button");
    button_qpos_ = joint_qpos_adr("btnbox_joint");
    button_dof_ = joint_dof_adr("btnbox_joint");
    finish_construction();
  }

  // The observed button point: button body + (0, -0.193, 0).
  Eigen::Vector3d button() const {
    const mjtNum* p = data()->xpos + 3 * button_body_;
    return {p[0], p[1] - 0.193, p[2]};
  }
  double press() const { return data()->qpos[button_qpos_]; }

  Eigen::Matrix<double, 14, 1> object_frame() const override {
    Eigen::Matrix<double, 14, 1> f = Eigen::Matrix<double, 14, 1>::Zero();
    f.head<3>() = button();
    for (int i = 0; i < 4; ++i) f[3 + i] = data()->xquat[4 * button_body_ + i];
    return f;
  }

 protected:
  void place_objects(Rng& rng) override {
    const Eigen::Vector3d box(rng.uniform(-0.1, 0.1), rng.uniform(0.85, 0.9), 0.115);
    set_placement(box);
    set_user_vec(mw_userdata::kObjInit, box);
    set_user_vec(mw_userdata::kTarget, box + Eigen::Vector3d(0.0, -0.1, 0.0));  // the `hole` site
    data()->qpos[button_qpos_] = 0.0;
    data()->qvel[button_dof_] = 0.0;
  }

  double compute_reward() const override {
    const Eigen::Vector3d o = button(), t = tcp();
    const double reach = (o - t).norm();
    const double reach_init = (o - init_tcp()).norm();
    const double error = std::fabs(target_pos().y() - o.y());
    const double near = long_tail(reach, 0.0, 0.05, reach_init);
    const double pressed = long_tail(error, 0.0, 0.005, kPressDistance);
    // The "closed" factor is the finger opening: this task rewards an open gripper.
    double reward = 2.0 * hamacher(std::max(finger_opening(), 0.0), near);
    if (reach <= 0.05) reward += 8.0 * pressed;
    return reward;
  }

  bool compute_success() const override { return std::fabs(target_pos().y() - button().y()) <= 0.02; }

 private:
  int button_body_ = -1, button_qpos_ = -1, button_dof_ = -1;
};

}  // namespace

std::unique_ptr<MetaworldTask> make_mw_button_press(const MetaworldOptions& options) {
  return std::make_unique<ButtonPressTask>(options);
}

}  // namespace surf
