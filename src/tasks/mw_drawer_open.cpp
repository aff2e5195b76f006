// Meta-world drawer-open-v2 (spec/metaworld-figures.md §4.5): pull the drawer out by its handle.
#include <cmath>

#include "tasks/metaworld_reward.h"
#include "tasks/metaworld_tasks.h"

namespace surf {
namespace {

constexpr double kMaxDistance = 0.2;

class DrawerOpenTask : public MetaworldTask {
 public:
  explicit DrawerOpenTask(const MetaworldOptions& options)
      : MetaworldTask("mw-drawer-open", "mw_drawer_open.xml", {0.0, 0.6, 0.2}, "drawer", options) {
    drawer_link_ = body_id("drawer_link");
    slide_qpos_ = joint_qpos_adr("goal_slidey");
    slide_dof_ = joint_dof_adr("goal_slidey");
    finish_construction();
  }

  // The observed handle point: drawer_link + (0, -0.16, 0), 1 cm in front of the handle bar.
  Eigen::Vector3d handle() const {
    const mjtNum* p = data()->xpos + 3 * drawer_link_;
    return {p[0], p[1] - 0.16, p[2]};
  }
  double slide() const { return data()->qpos[slide_qpos_]; }

  Eigen::Matrix<double, 14, 1> object_frame() const override {
    Eigen::Matrix<double, 14, 1> f = Eigen::Matrix<double, 14, 1>::Zero();
    f.head<3>() = handle();
    for (int i = 0; i < 4; ++i) f[3 + i] = data()->xquat[4 * drawer_link_ + i];
    return f;
  }

 protected:
  void place_objects(Rng& rng) override {
    const Eigen::Vector3d drawer(rng.uniform(-0.1, 0.1), 0.9, 0.0);
    set_placement(drawer);
    set_user_vec(mw_userdata::kObjInit, drawer);
    set_user_vec(mw_userdata::kTarget, drawer + Eigen::Vector3d(0.0, -0.36, 0.09));
    data()->qpos[slide_qpos_] = 0.0;
    data()->qvel[slide_dof_] = 0.0;
  }

  double compute_reward() const override {
    const Eigen::Vector3d c = handle(), h = hand(), target = target_pos();
    const double open = long_tail((c - target).norm(), 0.0, 0.02, kMaxDistance);
    const Eigen::Vector3d scale(3.0, 3.0, 1.0);
    const Eigen::Vector3d c0 = target + Eigen::Vector3d(0.0, 0.2, 0.0);
    const double margin = ((c0 - init_tcp()).cwiseProduct(scale)).norm();
    const double cage = long_tail(((c - h).cwiseProduct(scale)).norm(), 0.0, 0.01, margin);
    return 5.0 * (cage + open);
  }

  bool compute_success() const override { return (handle() - target_pos()).norm() <= 0.03; }

 private:
  int drawer_link_ = -1, slide_qpos_ = -1, slide_dof_ = -1;
};

}  // namespace

std::unique_ptr<MetaworldTask> make_mw_drawer_open(const MetaworldOptions& options) {
  return std::make_unique<DrawerOpenTask>(options);
}

}  // namespace surf
