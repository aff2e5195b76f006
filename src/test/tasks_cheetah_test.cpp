// cheetah-run: observation blocks, the reward clip(v_x / 10, 0, 1) (spec/surf.md §9.4), reward bounds on
// random rollouts and the settled initial state.
#include <cmath>

#include "surf/tasks/task.h"
#include "tasks_test_util.h"

namespace surf {
namespace test {
namespace {

MujocoTask& as_mujoco(Task& task) { return dynamic_cast<MujocoTask&>(task); }

TEST(CheetahObservation, PositionWithoutRootxThenAllVelocities) {
  const auto task = make_task("cheetah-run");
  MujocoTask& mj = as_mujoco(*task);
  task->reset(5);
  Rng rng(6);
  for (int t = 0; t < 100; ++t) task->step(random_action(rng, 6));
  const Eigen::VectorXd obs = task->observation();
  const mjData* d = mj.data();
  ASSERT_EQ(obs.size(), 17);
  EXPECT_NE(d->qpos[0], 0.0);  // rootx moved, but is not observed
  for (int i = 0; i < 8; ++i) EXPECT_EQ(obs[i], d->qpos[1 + i]) << i;
  for (int i = 0; i < 9; ++i) EXPECT_EQ(obs[8 + i], d->qvel[i]) << i;
}

TEST(CheetahReward, LinearInForwardSpeedUpToTenMetresPerSecond) {
  const auto task = make_task("cheetah-run");
  MujocoTask& mj = as_mujoco(*task);
  task->reset(1);
  for (double vx : {-3.0, 0.0, 2.5, 5.0, 9.0, 10.0, 12.0}) {
    SimState s = mj.save_state();
    std::fill(s.qvel.begin(), s.qvel.end(), 0.0);
    s.qvel[0] = vx;  // rootx: the whole body moves at vx
    mj.restore_state(s);
    EXPECT_NEAR(mj.data()->sensordata[0], vx, 1e-12);
    EXPECT_NEAR(mj.current_reward(), std::clamp(vx / 10.0, 0.0, 1.0), 1e-12) << vx;
  }
}

TEST(CheetahReward, InUnitIntervalOverRandomRolloutsWithoutWarnings) {
  const auto task = make_task("cheetah-run");
  Rng rng(21);
  const auto [lo, hi] = random_rollout_reward_range(*task, rng, 200, 2, 1000);
  EXPECT_EQ(lo, 0.0);  // moving backwards or standing still happens under random actions
  EXPECT_GT(hi, 0.0);
  EXPECT_EQ(physics_warnings(as_mujoco(*task).data()), 0);
}

TEST(CheetahInit, SettledOnTheGroundAtTimeZeroAndSeedDependent) {
  const auto task = make_task("cheetah-run");
  MujocoTask& mj = as_mujoco(*task);
  const mjModel* m = mj.model();
  Eigen::VectorXd previous;
  for (int seed = 0; seed < 20; ++seed) {
    const Eigen::VectorXd obs = task->reset(seed);
    const mjData* d = mj.data();
    EXPECT_EQ(d->time, 0.0);
    EXPECT_GT(d->ncon, 0) << "after 2 s of settling the cheetah rests on the ground";
    // Settled: slow, and the torso is near its resting height (rootz = 0 is the 0.7 m model pose).
    EXPECT_LT(Eigen::Map<const Eigen::VectorXd>(d->qvel, 9).cwiseAbs().maxCoeff(), 0.5) << seed;
    EXPECT_LT(std::fabs(d->qpos[1]), 0.5) << seed;
    // Joint limits are soft, so settled joints may sit slightly past them.
    for (int j = 3; j < 9; ++j) {
      EXPECT_GE(d->qpos[j], m->jnt_range[2 * j] - 0.2) << seed << " joint " << j;
      EXPECT_LE(d->qpos[j], m->jnt_range[2 * j + 1] + 0.2) << seed << " joint " << j;
    }
    if (seed > 0) {
      EXPECT_NE(obs, previous);
    }
    previous = obs;
  }
  EXPECT_EQ(physics_warnings(mj.data()), 0);
}

}  // namespace
}  // namespace test
}  // namespace surf
