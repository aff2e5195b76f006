// Meta-world hammer-v2 (spec/metaworld-figures.md §4.1): pick up the hammer and drive the nail into the block.
#include <algorithm>
#include <cmath>

#include "tasks/metaworld_reward.h"
#include "tasks/metaworld_tasks.h"

namespace surf {
namespace {

const Eigen::Vector3d kTarget(0.24, 0.74, 0.11);  // the `goal` site, fixed
constexpr double kHandleHalfLength = 0.07;

class HammerTask : public MetaworldTask {
 public:
  explicit HammerTask(const MetaworldOptions& options)
      : MetaworldTask("mw-hammer", "mw_hammer.xml", {0.0, 0.4, 0.2}, "", options) {
    hammer_body_ = body_id("hammer");
    nail_body_ = body_id("nail_link");
    free_qpos_ = joint_qpos_adr("hammer_joint");
    free_dof_ = joint_dof_adr("hammer_joint");
    nail_qpos_ = joint_qpos_adr("NailSlideJoint");
    finish_construction();
  }

  Eigen::Vector3d hammer() const { return body_vec(hammer_body_); }
  double nail() const { return data()->qpos[nail_qpos_]; }

  // f[4:7] hammer, f[7:11] its xquat, f[11:14] nail, f[14:18] its xquat.
  Eigen::Matrix<double, 14, 1> object_frame() const override {
    Eigen::Matrix<double, 14, 1> f;
    f.segment<3>(0) = hammer();
    for (int i = 0; i < 4; ++i) f[3 + i] = data()->xquat[4 * hammer_body_ + i];
    f.segment<3>(7) = body_vec(nail_body_);
    for (int i = 0; i < 4; ++i) f[10 + i] = data()->xquat[4 * nail_body_ + i];
    return f;
  }

 protected:
  void place_objects(Rng& rng) override {
    const Eigen::Vector3d start(rng.uniform(-0.1, 0.1), rng.uniform(0.4, 0.5), 0.0);
    mjData* d = data();
    // The orientation stays as the hand reset left it; z = 0 sinks the hammer in, contact lifts it back.
    for (int i = 0; i < 3; ++i) d->qpos[free_qpos_ + i] = start[i];
    for (int i = 0; i < 6; ++i) d->qvel[free_dof_ + i] = 0.0;
    set_user_vec(mw_userdata::kObjInit, start);
    set_user_vec(mw_userdata::kTarget, kTarget);
  }

  double compute_reward() const override {
    const Eigen::Vector3d h = hand(), p = hammer();
    const Eigen::Vector3d head = p + Eigen::Vector3d(0.16, 0.06, 0.0);  // world offset, not rotated
    Eigen::Vector3d grasp_point = p;
    if (std::fabs(p.x() - h.x()) < kHandleHalfLength) grasp_point.x() = h.x();
    const mjtNum* q = data()->xquat + 4 * hammer_body_;
    const double quat_error = std::sqrt((q[0] - 1) * (q[0] - 1) + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    const double upright = std::max(1.0 - quat_error / 0.4, 0.0);
    CagingInputs in;
    in.grip_action = last_grip_action();
    in.object = grasp_point;
    in.object_init = obj_init_pos();
    in.tcp = tcp();
    in.tcp_init = init_tcp();
    in.left_pad = left_pad();
    in.right_pad = right_pad();
    in.object_reach_radius = 0.015;
    in.pad_success_thresh = 0.02;
    in.xz_thresh = 0.01;
    in.high_density = true;
    const double grab = gripper_caging_reward(in);
    const double place = 0.1 * (head.z() > 0.02 ? 1.0 : 0.0) + 0.9 * long_tail((kTarget - head).norm(), 0.0, 0.02, 0.2);
    const double reward = (2.0 * grab + 6.0 * place) * upright;
    return compute_success() && reward > 5.0 ? 10.0 : reward;
  }

  bool compute_success() const override { return nail() > 0.09; }

 private:
  Eigen::Vector3d body_vec(int body) const {
    const mjtNum* p = data()->xpos + 3 * body;
    return {p[0], p[1], p[2]};
  }

  int hammer_body_ = -1, nail_body_ = -1, free_qpos_ = -1, free_dof_ = -1, nail_qpos_ = -1;
};

}  // namespace

std::unique_ptr<MetaworldTask> make_mw_hammer(const MetaworldOptions& options) {
  return std::make_unique<HammerTask>(options);
}

}  // namespace surf
