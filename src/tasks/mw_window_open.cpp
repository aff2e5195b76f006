// Meta-world window-open-v2 (spec/metaworld-figures.md §4.6): slide the pane along +x by pushing its handle.
#include <cmath>

#include "tasks/metaworld_reward.h"
#include "tasks/metaworld_tasks.h"

namespace surf {
namespace {

constexpr int kHandleStart = mw_userdata::kExtra;  // 3: handle point at reset (handle_0)

class WindowOpenTask : public MetaworldTask {
 public:
  explicit WindowOpenTask(const MetaworldOptions& options)
      : MetaworldTask("mw-window-open", "mw_window_open.xml", {0.0, 0.4, 0.2}, "window", options) {
    handle_site_ = site_id("handleOpenStart");
    slide_qpos_ = joint_qpos_adr("window_slide");
    slide_dof_ = joint_dof_adr("window_slide");
    finish_construction();
  }

  // f[4:7] handle point, the quaternion slot is zero in the original.
  Eigen::Matrix<double, 14, 1> object_frame() const override {
    Eigen::Matrix<double, 14, 1> f = Eigen::Matrix<double, 14, 1>::Zero();
    f.head<3>() = site_pos(handle_site_);
    return f;
  }

  double slide() const { return data()->qpos[slide_qpos_]; }

 protected:
  void place_objects(Rng& rng) override {
    const Eigen::Vector3d window(rng.uniform(-0.1, 0.1), rng.uniform(0.7, 0.9), 0.16);
    set_placement(window);
    set_user_vec(mw_userdata::kObjInit, window);
    set_user_vec(mw_userdata::kTarget, window + Eigen::Vector3d(0.2, 0.0, 0.0));
    data()->qpos[slide_qpos_] = 0.0;
    data()->qvel[slide_dof_] = 0.0;
    mj_forward(model(), data());
    set_user_vec(kHandleStart, site_pos(handle_site_));
  }

  double compute_reward() const override {
    const Eigen::Vector3d handle = site_pos(handle_site_), target = target_pos();
    const double error = std::fabs(handle.x() - target.x());
    const double error_init = std::fabs(obj_init_pos().x() - target.x());
    const double in_place = long_tail(error, 0.0, 0.05, std::fabs(error_init - 0.05));
    const double reach_margin = std::fabs((user_vec(kHandleStart) - init_tcp()).norm() - 0.02);
    const double reach = long_tail((handle - tcp()).norm(), 0.0, 0.02, reach_margin);
    return 10.0 * hamacher(reach, in_place);
  }

  bool compute_success() const override {
    return std::fabs(site_pos(handle_site_).x() - target_pos().x()) <= 0.05;
  }

 private:
  int handle_site_ = -1, slide_qpos_ = -1, slide_dof_ = -1;
};

}  // namespace

std::unique_ptr<MetaworldTask> make_mw_window_open(const MetaworldOptions& options) {
  return std::make_unique<WindowOpenTask>(options);
}

}  // namespace surf
