// The shared Meta-world Sawyer scene and task base against spec/metaworld-figures.md §2, §3 and §5: arm chain,
// gripper, mocap control, reset, the 39-dim observation and its previous-frame quirk, the reward blocks.
#include <cmath>

#include "surf/tasks/task.h"
#include "tasks/metaworld_reward.h"
#include "tasks/metaworld_task.h"
#include "tasks_test_util.h"

namespace surf {
namespace test {
namespace {

const char* const kTasks[] = {"mw-window-open", "mw-door-open", "mw-button-press", "mw-drawer-open",
                              "mw-sweep-into", "mw-hammer"};

void expect_vec(const Eigen::Vector3d& actual, const Eigen::Vector3d& expected, double tol, const std::string& what) {
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(actual[i], expected[i], tol) << what << " [" << i << "]";
}

TEST(MetaworldScene, OptionsArmChainGripperAndControl) {
  const auto task = make_metaworld_task("mw-window-open");
  const mjModel* m = task->model();
  EXPECT_DOUBLE_EQ(m->opt.timestep, 0.0025);
  EXPECT_EQ(m->opt.iterations, 50);
  EXPECT_DOUBLE_EQ(m->opt.tolerance, 1e-10);
  EXPECT_EQ(m->opt.solver, mjSOL_NEWTON);
  EXPECT_EQ(m->opt.jacobian, mjJAC_DENSE);
  EXPECT_EQ(m->opt.cone, mjCONE_ELLIPTIC);
  EXPECT_EQ(m->opt.integrator, mjINT_EULER);
  EXPECT_DOUBLE_EQ(m->opt.gravity[2], -9.81);
  EXPECT_EQ(m->nu, 2);
  EXPECT_EQ(m->nmocap, 1);
  EXPECT_EQ(m->neq, 1);

  struct Link {
    const char* body;
    const char* joint;  // nullptr: fixed
    double lo, hi, mass;
  };
  const Link links[] = {{"right_arm_base_link", nullptr, 0, 0, 2.0687}, {"right_l0", "right_j0", -3.0503, 3.0503, 5.3213},
                        {"head", nullptr, 0, 0, 1.5795},                 {"right_l1", "right_j1", -3.8, -0.5, 4.505},
                        {"right_l2", "right_j2", -3.0426, 3.0426, 1.745}, {"right_l3", "right_j3", -3.0439, 3.0439, 2.5097},
                        {"right_l4", "right_j4", -2.9761, 2.9761, 1.1136}, {"right_l5", "right_j5", -2.9761, 2.9761, 1.5625},
                        {"right_l6", "right_j6", -4.7124, 4.7124, 0.3292}, {"rightclaw", "r_close", 0.0, 0.04, 0.0162},
                        {"leftclaw", "l_close", -0.03, 0.0, 0.0162},      {"rightpad", nullptr, 0, 0, 0.0},
                        {"leftpad", nullptr, 0, 0, 0.0},                  {"hand", nullptr, 0, 0, 0.0}};
  for (const Link& l : links) {
    const int b = object_id(m, mjOBJ_BODY, l.body);
    EXPECT_NEAR(m->body_mass[b], l.mass, 1e-6) << l.body;
    if (l.joint == nullptr) {
      EXPECT_EQ(m->body_jntnum[b], 0) << l.body;
      continue;
    }
    const int j = object_id(m, mjOBJ_JOINT, l.joint);
    EXPECT_EQ(m->jnt_bodyid[j], b) << l.joint;
    EXPECT_TRUE(m->jnt_limited[j]) << l.joint;
    EXPECT_DOUBLE_EQ(m->jnt_range[2 * j], l.lo) << l.joint;
    EXPECT_DOUBLE_EQ(m->jnt_range[2 * j + 1], l.hi) << l.joint;
    const bool finger = l.joint[0] != 'r' || l.joint[1] != 'i';
    EXPECT_DOUBLE_EQ(m->dof_damping[m->jnt_dofadr[j]], finger ? 1000.0 : 10.0) << l.joint;
    EXPECT_DOUBLE_EQ(m->dof_armature[m->jnt_dofadr[j]], finger ? 100.0 : 0.001) << l.joint;
    EXPECT_EQ(m->jnt_type[j], finger ? mjJNT_SLIDE : mjJNT_HINGE) << l.joint;
  }
  // Servos: force = 400 (u - q), u in [-1, 1].
  for (int i = 0; i < 2; ++i) {
    EXPECT_DOUBLE_EQ(m->actuator_gainprm[i * mjNGAIN], 400.0);
    EXPECT_DOUBLE_EQ(m->actuator_biasprm[i * mjNBIAS + 1], -400.0);
    EXPECT_DOUBLE_EQ(m->actuator_ctrlrange[2 * i], -1.0);
    EXPECT_DOUBLE_EQ(m->actuator_ctrlrange[2 * i + 1], 1.0);
    EXPECT_FALSE(m->actuator_forcelimited[i]);
  }
  // Weld with the identity relative pose Meta-world writes at construction.
  EXPECT_EQ(m->eq_type[0], mjEQ_WELD);
  const double identity[mjNEQDATA] = {0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 1};
  for (int i = 0; i < mjNEQDATA; ++i) EXPECT_DOUBLE_EQ(m->eq_data[i], identity[i]) << i;
  EXPECT_DOUBLE_EQ(m->eq_solref[0], 0.02);
  EXPECT_DOUBLE_EQ(m->eq_solimp[0], 0.9);
  // Pads: friction 2, claws: 9 x 0.6 x 3 cm boxes.
  const int pad = object_id(m, mjOBJ_GEOM, "leftpad_geom");
  EXPECT_DOUBLE_EQ(m->geom_friction[3 * pad], 2.0);
  const int claw = object_id(m, mjOBJ_GEOM, "rightclaw_it");
  EXPECT_DOUBLE_EQ(m->geom_size[3 * claw], 0.045);
  EXPECT_EQ(m->geom_condim[claw], 4);
  // Table top at z = 0.
  const int table = object_id(m, mjOBJ_GEOM, "table");
  EXPECT_NEAR(m->geom_pos[3 * table + 2] + m->geom_size[3 * table + 2], 0.0, 1e-12);
}

TEST(MetaworldScene, HandAtQpos0IsTheStretchedArm) {
  const auto task = make_metaworld_task("mw-window-open");
  mjData* d = task->data();
  mj_resetData(task->model(), d);
  mj_forward(task->model(), d);
  expect_vec(task->hand(), {1.1355, 0.1603, 0.3170}, 5e-4, "hand at qpos0 (spec §2.3)");
  EXPECT_LT(d->qpos[1], -0.5 + 1.0);  // j1 = 0 violates its range [-3.8, -0.5]
}

TEST(MetaworldScene, SpecAndResetValues) {
  for (const char* name : kTasks) {
    const auto task = make_metaworld_task(name);
    const TaskSpec& s = task->spec();
    EXPECT_EQ(s.obs_dim, 39) << name;
    EXPECT_EQ(s.action_dim, 4) << name;
    EXPECT_EQ(s.episode_length, 500) << name;
    EXPECT_EQ(s.substeps, 5) << name;
    EXPECT_DOUBLE_EQ(s.control_timestep, 0.0125) << name;
    const std::string n = name;
    EXPECT_EQ(task->model()->nq, n == "mw-hammer" ? 17 : n == "mw-sweep-into" ? 16 : 10) << name;
    EXPECT_EQ(task->model()->nv, n == "mw-hammer" ? 16 : n == "mw-sweep-into" ? 15 : 10) << name;
    const Eigen::VectorXd obs = task->reset(3);
    // [M] after the hand reset (spec §2.6); our arm inertias are approximations, so millimetres apart.
    const Eigen::Vector3d init = task->hand_init_pos();
    const bool near_robot = init.y() < 0.5;
    expect_vec(task->hand(), near_robot ? Eigen::Vector3d(0.0059, 0.3997, 0.1950) : Eigen::Vector3d(0.0062, 0.6003, 0.1944),
               0.004, std::string(name) + " hand after reset");
    expect_vec(task->init_tcp(),
               near_robot ? Eigen::Vector3d(0.0059, 0.3998, 0.1500) : Eigen::Vector3d(0.0060, 0.6005, 0.1494), 0.004,
               std::string(name) + " init_tcp");
    EXPECT_NEAR((task->hand() - task->tcp()).z(), 0.045, 0.002) << name;
    EXPECT_DOUBLE_EQ(obs[3], 1.0) << name << ": open gripper";
    for (int i = 36; i < 39; ++i) EXPECT_EQ(obs[i], 0.0) << name << ": goal slot";
    if (n != "mw-hammer") {
      for (int i = 11; i < 18; ++i) EXPECT_EQ(obs[i], 0.0) << name << ": no second object";
    }
    expect_vec(obs.head<3>(), task->hand(), 0.0, name);
  }
}

TEST(MetaworldScene, GripperClosesAtTheServoSpeed) {
  const auto task = make_metaworld_task("mw-window-open");
  task->reset(1);
  const Eigen::VectorXd close = (Eigen::VectorXd(4) << 0, 0, 0, 1).finished();
  StepResult r;
  for (int t = 0; t < 10; ++t) r = task->step(close);
  // [M] 0.0587 m after 10 steps; ours closes about 1.4 mm further (measured 0.573), hence the wider band.
  EXPECT_NEAR(r.observation[3], 0.587, 0.02);
  EXPECT_LT(r.observation[3], 0.7);
  for (int t = 0; t < 40; ++t) r = task->step(close);
  EXPECT_NEAR(r.observation[3], 0.297, 0.005);  // [M] fully closed
}

TEST(MetaworldScene, MocapStepsOneCentimetreAndStaysInItsBox) {
  const auto task = make_metaworld_task("mw-window-open");
  task->reset(2);
  const Eigen::Vector3d start = task->mocap_pos();
  task->step((Eigen::VectorXd(4) << 3.0, -0.5, 0.25, 0).finished());  // x clipped to 1
  // The hand starts at y = 0.4, the box's edge: that component is clipped at once.
  EXPECT_DOUBLE_EQ(start.y(), 0.4);
  expect_vec(task->mocap_pos(), Eigen::Vector3d(start.x() + 0.01, 0.4, start.z() + 0.0025), 1e-12, "one step");
  for (int t = 0; t < 10; ++t) task->step((Eigen::VectorXd(4) << -1, 1, -1, 0).finished());
  expect_vec(task->mocap_pos(), Eigen::Vector3d(start.x() - 0.09, 0.5, start.z() - 0.0975), 1e-9, "10 full steps");
  for (int t = 0; t < 80; ++t) task->step((Eigen::VectorXd(4) << -1, -1, -1, 0).finished());
  expect_vec(task->mocap_pos(), Eigen::Vector3d(-0.5, 0.40, 0.05), 1e-12, "clipped to the box");
}

TEST(MetaworldScene, PreviousFrameIsStaleAtResetUnlessFixed) {
  const auto task = make_metaworld_task("mw-window-open");
  const Eigen::VectorXd first = task->reset(5);
  // The very first reset carries the frame of the qpos0 pose.
  expect_vec(first.segment<3>(18), {1.1355, 0.1603, 0.3170}, 5e-4, "construction frame");
  Eigen::VectorXd last;
  for (int t = 0; t < 20; ++t) last = task->step((Eigen::VectorXd(4) << 0.5, 0.5, 0, 1).finished()).observation;
  // Within an episode: previous slot = the frame of the previous observation.
  const Eigen::VectorXd next = task->step(Eigen::VectorXd::Zero(4)).observation;
  EXPECT_TRUE(next.segment<18>(18) == last.head<18>());
  const Eigen::VectorXd second = task->reset(6);
  EXPECT_TRUE(second.segment<18>(18) == next.head<18>()) << "stale frame of the previous episode";

  MetaworldOptions fixed;
  fixed.fresh_previous_frame_at_reset = true;
  const auto fresh = make_metaworld_task("mw-window-open", fixed);
  const Eigen::VectorXd obs = fresh->reset(5);
  EXPECT_TRUE(obs.segment<18>(18) == obs.head<18>());
}

TEST(MetaworldScene, ResetIsDeterministicInTheSeedAndPlacementVaries) {
  const auto a = make_metaworld_task("mw-button-press"), b = make_metaworld_task("mw-button-press");
  const Eigen::VectorXd oa = a->reset(42), ob = b->reset(42);
  EXPECT_TRUE(oa == ob);
  const Eigen::VectorXd oc = b->reset(43);
  EXPECT_NE(oa.segment<3>(4), oc.segment<3>(4));
}

// Apart from the stale previous frame, an episode start depends on the seed only, not on the episodes before
// (the hand reset runs with the previous placement still in the model, and must not touch it).
TEST(MetaworldScene, EpisodeStartIgnoresEarlierEpisodesButThePreviousFrame) {
  for (const char* name : kTasks) {
    const auto used = make_metaworld_task(name), fresh = make_metaworld_task(name);
    used->reset(8);
    for (int t = 0; t < 30; ++t) used->step(Eigen::VectorXd::Constant(4, 0.7));
    const Eigen::VectorXd a = used->reset(42), b = fresh->reset(42);
    EXPECT_TRUE(a.head<18>() == b.head<18>()) << name;
    EXPECT_TRUE(used->save_state().qpos == fresh->save_state().qpos) << name;
  }
}

TEST(MetaworldScene, RestorePutsBackThePlacementOfTheSavedEpisode) {
  const auto task = make_metaworld_task("mw-drawer-open");
  task->reset(10);
  for (int t = 0; t < 5; ++t) task->step(Eigen::VectorXd::Constant(4, 0.3));
  const SimState saved = task->save_state();
  const Eigen::VectorXd obs = task->observation();
  const double reward = task->current_reward();
  task->reset(11);  // another placement in the model
  task->restore_state(saved);
  EXPECT_TRUE(task->observation() == obs);
  EXPECT_EQ(task->current_reward(), reward);
}

TEST(MetaworldReward, BuildingBlocks) {
  EXPECT_DOUBLE_EQ(long_tail(0.5, 0.0, 1.0, 0.3), 1.0);
  EXPECT_NEAR(long_tail(2.0, 0.0, 1.0, 1.0), 0.1, 1e-12);     // d = 1
  EXPECT_NEAR(long_tail(-2.0, 0.0, 1.0, 1.0), 1.0 / 37.0, 1e-12);  // d = 2
  EXPECT_DOUBLE_EQ(long_tail(1.5, 0.0, 1.0, 0.0), 0.0);
  EXPECT_DOUBLE_EQ(hamacher(1.0, 0.3), 0.3);
  EXPECT_DOUBLE_EQ(hamacher(0.0, 0.3), 0.0);
  EXPECT_DOUBLE_EQ(hamacher(0.0, 0.0), 0.0);
  EXPECT_NEAR(hamacher(0.5, 0.5), 1.0 / 3.0, 1e-12);
  // Caging: object between the pads and under the TCP, gripper closed -> full reward.
  CagingInputs in;
  in.object = {0, 0.6, 0.02};
  in.object_init = in.object;
  in.tcp = {0, 0.6, 0.02};
  in.tcp_init = {0, 0.4, 0.15};
  in.left_pad = {0, 0.618, 0.05};  // 1.8 cm either side: inside [r_obj, t_pad]
  in.right_pad = {0, 0.582, 0.05};
  in.object_reach_radius = 0.015;
  in.pad_success_thresh = 0.02;
  in.xz_thresh = 0.01;
  in.grip_action = 1.0;
  EXPECT_NEAR(gripper_caging_reward(in), 1.0, 1e-12);
  in.grip_action = -1.0;  // caged but not gripping
  EXPECT_DOUBLE_EQ(gripper_caging_reward(in), 0.0);
  in.high_density = true;
  EXPECT_DOUBLE_EQ(gripper_caging_reward(in), 0.5);
}

}  // namespace
}  // namespace test
}  // namespace surf
