// walker-stand/walk/run: the observation blocks mean what docs/tasks.md says, the rewards follow dm_control
// (spec/surf.md §9.3) on known states and stay in [0, 1] on random rollouts, and the initial state is
// randomised as in DMC.
#include <cmath>
#include <limits>

#include "surf/tasks/task.h"
#include "surf/tasks/tolerance.h"
#include "tasks_test_util.h"

namespace surf {
namespace test {
namespace {

MujocoTask& as_mujoco(Task& task) { return dynamic_cast<MujocoTask&>(task); }

// Puts the walker into a chosen state (qpos, qvel) and recomputes everything derived from it.
void set_state(MujocoTask& task, const std::vector<double>& qpos, const std::vector<double>& qvel) {
  SimState s = task.save_state();
  s.qpos = qpos;
  s.qvel = qvel;
  task.restore_state(s);
}

const std::vector<double> kZero9(9, 0.0);

TEST(WalkerObservation, BlocksMatchTheirPhysicalMeaning) {
  const auto task = make_task("walker-walk");
  MujocoTask& mj = as_mujoco(*task);
  task->reset(7);
  Rng rng(8);
  for (int t = 0; t < 30; ++t) task->step(random_action(rng, 6));
  const Eigen::VectorXd obs = task->observation();
  const mjModel* m = mj.model();
  const mjData* d = mj.data();
  const char* bodies[] = {"torso",      "right_thigh", "right_leg", "right_foot",
                          "left_thigh", "left_leg",    "left_foot"};
  for (int i = 0; i < 7; ++i) {
    const int b = object_id(m, mjOBJ_BODY, bodies[i]);
    EXPECT_EQ(obs[2 * i], d->xmat[9 * b + 0]) << bodies[i];
    EXPECT_EQ(obs[2 * i + 1], d->xmat[9 * b + 2]) << bodies[i];
    // A planar body rotates about y only: (xx, xz) is a unit vector (cos, -sin of its pitch).
    EXPECT_NEAR(std::hypot(obs[2 * i], obs[2 * i + 1]), 1.0, 1e-9) << bodies[i];
  }
  // Height: torso z = 1.3 (its rest height) + rootz.
  EXPECT_NEAR(obs[14], 1.3 + d->qpos[0], 1e-12);
  for (int i = 0; i < 9; ++i) EXPECT_EQ(obs[15 + i], d->qvel[i]) << i;
  // The torso's pitch is the root hinge: xx = cos(rooty), xz = sin(rooty) for the axis (0, 1, 0).
  EXPECT_NEAR(obs[0], std::cos(d->qpos[2]), 1e-9);
  EXPECT_NEAR(obs[1], std::sin(d->qpos[2]), 1e-9);
}

TEST(WalkerReward, UprightStillWalkerAtStandingHeight) {
  for (const char* name : {"walker-stand", "walker-walk", "walker-run"}) {
    const auto task = make_task(name);
    MujocoTask& mj = as_mujoco(*task);
    task->reset(1);
    set_state(mj, kZero9, kZero9);  // all joints at 0: straight legs, torso at z = 1.3, feet on the floor
    ASSERT_NEAR(task->observation()[14], 1.3, 1e-12);
    const double reward = mj.current_reward();
    // stand = 1 (standing 1, upright 1); move = 0 for any positive target speed.
    EXPECT_NEAR(reward, std::string(name) == "walker-stand" ? 1.0 : 1.0 / 6.0, 1e-12) << name;
  }
}

TEST(WalkerReward, FollowsTheDmControlFormulas) {
  const auto walk = make_task("walker-walk");
  const auto run = make_task("walker-run");
  const auto stand = make_task("walker-stand");
  Rng rng(3);
  const double inf = std::numeric_limits<double>::infinity();
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<double> qpos(9, 0.0), qvel(9, 0.0);
    qpos[0] = rng.uniform(-1.2, 0.2);    // rootz: torso from 0.1 m to 1.5 m high
    qpos[2] = rng.uniform(-M_PI, M_PI);  // rooty: any pitch
    qvel[1] = rng.uniform(-2.0, 10.0);   // rootx velocity: the whole body moves along x
    double expected_stand = 0, pitch = qpos[2];
    for (auto* task : {walk.get(), run.get(), stand.get()}) {
      MujocoTask& mj = as_mujoco(*task);
      task->reset(1);
      set_state(mj, qpos, qvel);
      const double z = 1.3 + qpos[0];
      const double standing = tolerance(z, 1.2, inf, 0.6);
      const double upright = (1 + std::cos(pitch)) / 2;  // R_zz of a rotation about y
      expected_stand = (3 * standing + upright) / 4;
      // All bodies move with the root slide, so the torso subtree's x velocity is qvel[rootx].
      const double vx = qvel[1];
      double expected = expected_stand;
      if (task->spec().name == "walker-walk") expected *= (5 * std::clamp(vx, 0.0, 1.0) + 1) / 6;
      if (task->spec().name == "walker-run")
        expected *= (5 * tolerance(vx, 8, inf, 4, ToleranceSigmoid::kLinear, 0.5) + 1) / 6;
      EXPECT_NEAR(mj.current_reward(), expected, 1e-9) << task->spec().name << " z " << z << " vx " << vx;
    }
  }
}

TEST(WalkerReward, InUnitIntervalOverRandomRolloutsWithoutWarnings) {
  for (const char* name : {"walker-stand", "walker-walk", "walker-run"}) {
    const auto task = make_task(name);
    Rng rng(17);
    const auto [lo, hi] = random_rollout_reward_range(*task, rng, 100, 2, 300);
    EXPECT_LT(lo, hi) << name << ": the reward should vary along random rollouts";
    EXPECT_EQ(physics_warnings(as_mujoco(*task).data()), 0) << name;
  }
}

TEST(WalkerInit, LimitedJointsUniformInRangeRootPitchInPlusMinusPiSlidesAtZero) {
  const auto task = make_task("walker-walk");
  MujocoTask& mj = as_mujoco(*task);
  const mjModel* m = mj.model();
  const int n = 400;
  std::vector<double> mean(9, 0.0);
  double pitch_min = 10, pitch_max = -10;
  for (int seed = 0; seed < n; ++seed) {
    task->reset(seed);
    const mjData* d = mj.data();
    EXPECT_EQ(d->qpos[0], 0.0);
    EXPECT_EQ(d->qpos[1], 0.0);
    EXPECT_EQ(d->time, 0.0);
    for (int j = 0; j < 9; ++j) EXPECT_EQ(d->qvel[j], 0.0);
    for (int j = 3; j < 9; ++j) {
      ASSERT_GE(d->qpos[j], m->jnt_range[2 * j]);
      ASSERT_LE(d->qpos[j], m->jnt_range[2 * j + 1]);
    }
    for (int j = 0; j < 9; ++j) mean[j] += d->qpos[j] / n;
    pitch_min = std::min(pitch_min, d->qpos[2]);
    pitch_max = std::max(pitch_max, d->qpos[2]);
  }
  EXPECT_LT(pitch_min, -2.8);
  EXPECT_GT(pitch_max, 2.8);
  EXPECT_NEAR(mean[2], 0.0, 0.35);  // uniform in [-pi, pi]: sd of the mean = 1.81 / 20
  for (int j = 3; j < 9; ++j) {
    const double lo = m->jnt_range[2 * j], hi = m->jnt_range[2 * j + 1];
    EXPECT_NEAR(mean[j], (lo + hi) / 2, 0.2 * (hi - lo)) << "joint " << j;
  }
}

}  // namespace
}  // namespace test
}  // namespace surf
