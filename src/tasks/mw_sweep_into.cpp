// Meta-world sweep-into-v2 (spec/metaworld-figures.md §4.4): move the puck into the hole at (0, 0.84).
#include <algorithm>
#include <cmath>

#include "tasks/metaworld_reward.h"
#include "tasks/metaworld_tasks.h"

namespace surf {
namespace {

const Eigen::Vector3d kGoal(0.0, 0.84, 0.02);

class SweepIntoTask : public MetaworldTask {
 public:
  explicit SweepIntoTask(const MetaworldOptions& options)
      : MetaworldTask("mw-sweep-into", "mw_sweep_into.xml", {0.0, 0.6, 0.2}, "", options) {
    puck_body_ = body_id("obj");
    puck_geom_ = mj_name2id(model(), mjOBJ_GEOM, "puck");
    free_qpos_ = joint_qpos_adr("objjoint");
    free_dof_ = joint_dof_adr("objjoint");
    finish_construction();
  }

  Eigen::Vector3d puck() const {
    const mjtNum* p = data()->xpos + 3 * puck_body_;
    return {p[0], p[1], p[2]};
  }

  // f[4:7] puck position; f[7:11] its geom's orientation in scipy's order (x, y, z, w), w >= 0.
  Eigen::Matrix<double, 14, 1> object_frame() const override {
    Eigen::Matrix<double, 14, 1> f = Eigen::Matrix<double, 14, 1>::Zero();
    f.head<3>() = puck();
    mjtNum quat[4];
    mju_mat2Quat(quat, data()->geom_xmat + 9 * puck_geom_);
    const double sign = quat[0] < 0.0 ? -1.0 : 1.0;
    for (int i = 0; i < 3; ++i) f[3 + i] = sign * quat[1 + i];
    f[6] = sign * quat[0];
    return f;
  }

 protected:
  void place_objects(Rng& rng) override {
    double x = 0.0, y = 0.0;
    do {  // Meta-world redraws placements within 15 cm of the hole (in xy)
      x = rng.uniform(-0.1, 0.1);
      y = rng.uniform(0.6, 0.7);
    } while (std::hypot(x, y - kGoal.y()) < 0.15);
    mjData* d = data();
    const Eigen::Vector3d start(x, y, d->qpos[free_qpos_ + 2]);  // z as the hand reset left it
    set_user_vec(mw_userdata::kObjInit, start);
    set_user_vec(mw_userdata::kTarget, kGoal);
    for (int i = 0; i < 3; ++i) d->qpos[free_qpos_ + i] = start[i];
    for (int i = 0; i < 6; ++i) d->qvel[free_dof_ + i] = 0.0;
  }

  double compute_reward() const override {
    const Eigen::Vector3d o = puck(), obj0 = obj_init_pos();
    const Eigen::Vector3d goal(kGoal.x(), kGoal.y(), o.z());
    const double error = (o - goal).norm();
    const double in_place = long_tail(error, 0.0, 0.05, (obj0 - goal).norm());
    const double grasp = caging();
    const double reward = 2.0 * grasp + 6.0 * hamacher(grasp, in_place);
    return error < 0.05 ? 10.0 : reward;
  }

  bool compute_success() const override {
    const Eigen::Vector3d o = puck();
    return std::hypot(o.x() - kGoal.x(), o.y() - kGoal.y()) <= 0.05;
  }

 private:
  // The task's own caging term (spec §4.4). The "initial" pads are the current ones, as in the original
  // (mujoco-py views of the live body positions).
  double caging() const {
    const Eigen::Vector3d o = puck(), right = right_pad(), left = left_pad();
    const double delta_right = o.y() - right.y(), delta_left = left.y() - o.y();
    const double margin_right = std::fabs(std::fabs(o.y() - right.y()) - 0.05);
    const double margin_left = std::fabs(std::fabs(o.y() - left.y()) - 0.05);
    const double cage_y = hamacher(long_tail(delta_right, 0.02, 0.05, margin_right),
                                   long_tail(delta_left, 0.02, 0.05, margin_left));
    const double grip_y = hamacher(long_tail(delta_right, 0.02, 0.025, margin_right),
                                   long_tail(delta_left, 0.02, 0.025, margin_left));
    Eigen::Vector3d tcp_to_obj = tcp() - o, start = obj_init_pos() - init_tcp();
    tcp_to_obj.y() = 0.0;
    start.y() = 0.0;
    const double xz_margin = std::max(start.norm() - 0.01, 0.0);
    const double cage_xz = long_tail(tcp_to_obj.norm(), 0.0, 0.01, xz_margin);
    const double cage = hamacher(cage_y, cage_xz);
    const double grip = cage > 0.95 ? grip_y : 0.0;
    return (cage + grip) / 2.0;
  }

  int puck_body_ = -1, puck_geom_ = -1, free_qpos_ = -1, free_dof_ = -1;
};

}  // namespace

std::unique_ptr<MetaworldTask> make_mw_sweep_into(const MetaworldOptions& options) {
  return std::make_unique<SweepIntoTask>(options);
}

}  // namespace surf
