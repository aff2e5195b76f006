// The six Meta-world tasks against spec/metaworld-figures.md §4-5: sizes, joints, masses and sites of each model,
// the [M] reset values at the nominal placement (within the spec's ~1 % or the stated tolerance), success
// thresholds and quaternion conventions.
#include <cmath>

#include "tasks/metaworld_task.h"
#include "tasks_test_util.h"

namespace surf {
namespace test {
namespace {

using mw_userdata::kExtra;
using mw_userdata::kObjInit;
using mw_userdata::kPlacement;
using mw_userdata::kTarget;

void set_vec(SimState& s, int offset, const Eigen::Vector3d& v) {
  for (int i = 0; i < 3; ++i) s.userdata[offset + i] = v[i];
}

// Restores `task` at its reset state with the nominal placement written in.
void place_nominal(MetaworldTask& task, const Eigen::Vector3d& placement, const Eigen::Vector3d& target) {
  SimState s = task.save_state();
  set_vec(s, kPlacement, placement);
  set_vec(s, kObjInit, placement);
  set_vec(s, kTarget, target);
  task.restore_state(s);
}

// Sets one joint's qpos (through a state edit) and recomputes everything.
void set_joint(MetaworldTask& task, const char* joint, double value) {
  SimState s = task.save_state();
  const int j = mj_name2id(task.model(), mjOBJ_JOINT, joint);
  ASSERT_GE(j, 0) << joint;
  s.qpos[task.model()->jnt_qposadr[j]] = value;
  task.restore_state(s);
}

void expect_joint(const mjModel* m, const char* name, int type, double lo, double hi, double damping) {
  const int j = object_id(m, mjOBJ_JOINT, name);
  EXPECT_EQ(m->jnt_type[j], type) << name;
  EXPECT_TRUE(m->jnt_limited[j]) << name;
  EXPECT_DOUBLE_EQ(m->jnt_range[2 * j], lo) << name;
  EXPECT_DOUBLE_EQ(m->jnt_range[2 * j + 1], hi) << name;
  EXPECT_DOUBLE_EQ(m->dof_damping[m->jnt_dofadr[j]], damping) << name;
  // The default soft limit: button and drawer success depend on it (spec §6.3).
  EXPECT_DOUBLE_EQ(m->jnt_solref[mjNREF * j], 0.02) << name;
}

double body_mass(const mjModel* m, const char* name) { return m->body_mass[object_id(m, mjOBJ_BODY, name)]; }

TEST(MetaworldWindowOpen, ModelResetAndSuccess) {
  const auto task = make_metaworld_task("mw-window-open");
  const mjModel* m = task->model();
  expect_joint(m, "window_slide", mjJNT_SLIDE, 0.0, 0.2, 2.0);
  EXPECT_NEAR(body_mass(m, "windowb_a"), 0.6378, 1e-6);
  object_id(m, mjOBJ_SITE, "handleOpenStart");
  const Eigen::VectorXd first = task->reset(1);
  for (int i = 7; i < 11; ++i) EXPECT_EQ(first[i], 0.0) << "window quaternion slot";
  const Eigen::Vector3d window(-0.1, 0.785, 0.16);
  SimState s = task->save_state();
  set_vec(s, kExtra, window + Eigen::Vector3d(-0.04, -0.095, 0.0));  // handle_0
  task->restore_state(s);
  place_nominal(*task, window, window + Eigen::Vector3d(0.2, 0, 0));
  const Eigen::VectorXd obs = task->observation();
  EXPECT_NEAR(obs[4], -0.14, 1e-9);
  EXPECT_NEAR(obs[5], 0.69, 1e-9);
  EXPECT_NEAR(obs[6], 0.16, 1e-9);
  EXPECT_NEAR((obs.segment<3>(4) - task->init_tcp()).norm(), 0.325, 0.003);
  EXPECT_NEAR(task->current_reward(), 0.409, 0.409 * 0.02);
  set_joint(*task, "window_slide", 0.185);
  EXPECT_FALSE(task->current_success());
  set_joint(*task, "window_slide", 0.195);
  EXPECT_TRUE(task->current_success());
}

TEST(MetaworldDoorOpen, ModelResetAndSuccessBand) {
  const auto task = make_metaworld_task("mw-door-open");
  const mjModel* m = task->model();
  expect_joint(m, "doorjoint", mjJNT_HINGE, -2.0, 0.0, 2.0);
  EXPECT_NEAR(body_mass(m, "door_link"), 2.2298, 1e-6);
  task->reset(1);
  const Eigen::Vector3d door(0.1, 0.95, 0.15);
  place_nominal(*task, door, door + Eigen::Vector3d(-0.3, -0.45, 0.0));
  const Eigen::VectorXd obs = task->observation();
  EXPECT_NEAR(obs[4], 0.2907, 2e-4);
  EXPECT_NEAR(obs[5], 0.7429, 2e-4);
  EXPECT_NEAR(obs[6], 0.1500, 2e-4);
  // Handle orientation in scipy's (x, y, z, w) order, [M] (0.6908, -0.1506, 0.6909, 0.1512).
  const double expected_quat[4] = {0.6908, -0.1506, 0.6909, 0.1512};
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(obs[7 + i], expected_quat[i], 2e-3) << i;
  EXPECT_NEAR(task->current_reward(), 0.498, 0.498 * 0.02);  // a3 = 0 after reset
  // Success is a band of hinge angles, [-1.816, -1.383] (spec §4.2).
  for (const auto& [theta, success] : std::vector<std::pair<double, bool>>{
           {-1.37, false}, {-1.40, true}, {-1.6, true}, {-1.80, true}, {-1.83, false}, {-2.0, false}}) {
    set_joint(*task, "doorjoint", theta);
    EXPECT_EQ(task->current_success(), success) << theta;
    if (success) {
      EXPECT_DOUBLE_EQ(task->current_reward(), 10.0) << theta;
    }
  }
}

TEST(MetaworldButtonPress, ModelResetAndSoftLimitSuccess) {
  const auto task = make_metaworld_task("mw-button-press");
  const mjModel* m = task->model();
  expect_joint(m, "btnbox_joint", mjJNT_SLIDE, -0.06, 0.0, 1.0);
  const int j = object_id(m, mjOBJ_JOINT, "btnbox_joint");
  EXPECT_DOUBLE_EQ(m->jnt_stiffness[j], 0.5);
  EXPECT_DOUBLE_EQ(m->qpos_spring[m->jnt_qposadr[j]], 0.5);
  EXPECT_DOUBLE_EQ(m->jnt_axis[3 * j + 1], -1.0);
  EXPECT_NEAR(body_mass(m, "button"), 0.01, 1e-12);
  object_id(m, mjOBJ_SITE, "buttonStart");
  object_id(m, mjOBJ_SITE, "hole");
  task->reset(1);
  const Eigen::Vector3d box(0.0, 0.9, 0.115);
  place_nominal(*task, box, box + Eigen::Vector3d(0, -0.1, 0));
  const Eigen::VectorXd obs = task->observation();
  EXPECT_NEAR(obs[5], 0.707, 1e-9);
  EXPECT_NEAR(obs[6], 0.115, 1e-9);
  EXPECT_DOUBLE_EQ(obs[7], 1.0);  // xquat (w, x, y, z) = identity
  EXPECT_NEAR((obs.segment<3>(4) - task->tcp()).norm(), 0.309, 0.003);
  EXPECT_NEAR(task->current_reward(), 0.273, 0.273 * 0.02);
  set_joint(*task, "btnbox_joint", -0.070);
  EXPECT_FALSE(task->current_success());
  set_joint(*task, "btnbox_joint", -0.075);  // 1.5 cm beyond the joint limit
  EXPECT_TRUE(task->current_success());
}

TEST(MetaworldDrawerOpen, ModelResetAndSuccessAtTheLimit) {
  const auto task = make_metaworld_task("mw-drawer-open");
  const mjModel* m = task->model();
  expect_joint(m, "goal_slidey", mjJNT_SLIDE, -0.16, 0.0, 2.0);
  EXPECT_NEAR(body_mass(m, "drawer_link"), 0.38, 1e-9);
  task->reset(1);
  const Eigen::Vector3d drawer(0.0, 0.9, 0.0);
  place_nominal(*task, drawer, drawer + Eigen::Vector3d(0, -0.36, 0.09));
  const Eigen::VectorXd obs = task->observation();
  EXPECT_NEAR(obs[4], 0.0, 1e-9);
  EXPECT_NEAR(obs[5], 0.73, 1e-9);
  EXPECT_NEAR(obs[6], 0.09, 1e-9);
  EXPECT_NEAR(task->current_reward(), 1.24, 1.24 * 0.02);
  set_joint(*task, "goal_slidey", -0.158);
  EXPECT_FALSE(task->current_success());
  set_joint(*task, "goal_slidey", -0.1605);
  EXPECT_TRUE(task->current_success());
}

TEST(MetaworldSweepInto, ModelAndPuckEjectedOntoTheSurface) {
  const auto task = make_metaworld_task("mw-sweep-into");
  const mjModel* m = task->model();
  EXPECT_NEAR(body_mass(m, "obj"), 0.01, 1e-12);
  const Eigen::VectorXd obs = task->reset(1);
  EXPECT_NEAR(obs[6], 0.0699, 0.002) << "puck z after the hand reset [M]";
  EXPECT_GE(std::hypot(obs[4], obs[5] - 0.84), 0.15);
  EXPECT_NEAR(obs[10], 1.0, 1e-3) << "scipy quaternion (x, y, z, w) of an unrotated puck";
  EXPECT_FALSE(task->current_success());
  // The puck 4.9 cm from the hole centre succeeds, 5.1 cm does not.
  SimState s = task->save_state();
  const int adr = m->jnt_qposadr[object_id(m, mjOBJ_JOINT, "objjoint")];
  s.qpos[adr] = 0.049;
  s.qpos[adr + 1] = 0.84;
  task->restore_state(s);
  EXPECT_TRUE(task->current_success());
  EXPECT_DOUBLE_EQ(task->current_reward(), 10.0);
  s.qpos[adr] = 0.051;
  task->restore_state(s);
  EXPECT_FALSE(task->current_success());
}

TEST(MetaworldHammer, ModelRestingTiltAndNailSuccess) {
  const auto task = make_metaworld_task("mw-hammer");
  const mjModel* m = task->model();
  expect_joint(m, "NailSlideJoint", mjJNT_SLIDE, 0.0, 0.1, 2.0);
  EXPECT_NEAR(body_mass(m, "hammer"), 1.1, 1e-9);
  EXPECT_NEAR(m->body_ipos[3 * object_id(m, mjOBJ_BODY, "hammer")], 0.14545, 1e-4);
  EXPECT_NEAR(body_mass(m, "nail_link"), 0.0886, 1e-9);
  EXPECT_NEAR(m->site_pos[3 * object_id(m, mjOBJ_SITE, "goal") + 1], 0.74, 1e-12);
  task->reset(1);
  Eigen::VectorXd obs;
  for (int t = 0; t < 20; ++t) obs = task->step(Eigen::VectorXd::Zero(4)).observation;
  // Resting on the head discs: tilted about y, R_quat ~ 0.926 [M].
  const Eigen::Vector4d q = obs.segment<4>(7);
  const double upright = 1.0 - (q - Eigen::Vector4d(1, 0, 0, 0)).norm() / 0.4;
  EXPECT_NEAR(upright, 0.926, 0.01);
  EXPECT_NEAR(obs[6], 0.0284, 0.003);
  EXPECT_NEAR(obs[12], 0.64, 1e-6);  // nail y
  set_joint(*task, "NailSlideJoint", 0.089);
  EXPECT_FALSE(task->current_success());
  set_joint(*task, "NailSlideJoint", 0.091);
  EXPECT_TRUE(task->current_success());
}

}  // namespace
}  // namespace test
}  // namespace surf
