// quadruped-walk / quadruped-run as tasks: spec, initial state, observation layout, reward of known states,
// action mapping and divergence (spec/surf.md §8-9.5).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>

#include "surf/common/rng.h"
#include "surf/tasks/task.h"
#include "tasks/mujoco_task.h"

namespace surf {
namespace {

std::unique_ptr<MujocoTask> make_quadruped(const std::string& name) {
  std::unique_ptr<Task> task = make_task(name);
  auto* mujoco = dynamic_cast<MujocoTask*>(task.get());
  EXPECT_NE(mujoco, nullptr);
  task.release();
  return std::unique_ptr<MujocoTask>(mujoco);
}

// Puts the quadruped at rest in the air (no contact, legs at 0) with the given root orientation and root
// velocities (linear in the world frame, angular in the torso frame), then recomputes everything.
void place(MujocoTask& task, const double quat[4], const double linvel[3] = nullptr,
           const double angvel[3] = nullptr) {
  const mjModel* m = task.model();
  mjData* d = task.data();
  mj_resetData(m, d);
  d->qpos[2] = 1.5;
  for (int k = 0; k < 4; ++k) d->qpos[3 + k] = quat[k];
  for (int k = 0; k < 3; ++k) {
    d->qvel[k] = linvel ? linvel[k] : 0.0;
    d->qvel[3 + k] = angvel ? angvel[k] : 0.0;
  }
  mj_forward(m, d);
}

const double kIdentity[4] = {1, 0, 0, 0};

class Quadruped : public ::testing::TestWithParam<const char*> {
 protected:
  void SetUp() override {
    task_ = make_quadruped(GetParam());
    ASSERT_TRUE(task_);
  }
  double speed() const { return std::string(GetParam()) == "quadruped-walk" ? 0.5 : 5.0; }
  std::unique_ptr<MujocoTask> task_;
};

TEST_P(Quadruped, SpecMatchesDmc) {
  const TaskSpec& s = task_->spec();
  EXPECT_EQ(s.name, GetParam());
  EXPECT_EQ(s.domain, "quadruped");
  EXPECT_EQ(s.obs_dim, 78);
  EXPECT_EQ(s.action_dim, 12);
  EXPECT_EQ(s.episode_length, 1000);
  EXPECT_EQ(s.substeps, 4);
  EXPECT_DOUBLE_EQ(s.physics_timestep, 0.005);
  EXPECT_DOUBLE_EQ(s.control_timestep, 0.02);
  EXPECT_EQ(s.block("egocentric_state").offset, 0);
  EXPECT_EQ(s.block("egocentric_state").size, 44);
  EXPECT_EQ(s.block("torso_velocity").offset, 44);
  EXPECT_EQ(s.block("torso_upright").offset, 47);
  EXPECT_EQ(s.block("imu").offset, 48);
  EXPECT_EQ(s.block("imu").size, 6);
  EXPECT_EQ(s.block("force_torque").offset, 54);
  EXPECT_EQ(s.block("force_torque").size, 24);
  EXPECT_EQ(s.actuator_names.front(), "yaw_front_left");
  EXPECT_EQ(s.actuator_names.back(), "extend_back_left");
}

TEST_P(Quadruped, InitialStateIsRandomOrientationJustAboveTheFloor) {
  const mjModel* m = task_->model();
  double first_quat[4] = {0};
  for (uint64_t seed : {1u, 2u, 3u, 4u, 5u}) {
    const Eigen::VectorXd obs = task_->reset(seed);
    ASSERT_EQ(obs.size(), 78);
    EXPECT_TRUE(obs.allFinite());
    mjData* d = task_->data();
    EXPECT_EQ(d->qpos[0], 0.0);
    EXPECT_EQ(d->qpos[1], 0.0);
    const double z = d->qpos[2];
    EXPECT_NEAR(z / 0.01, std::round(z / 0.01), 1e-6) << "height found in 1 cm steps";
    double norm = 0;
    for (int k = 3; k < 7; ++k) norm += d->qpos[k] * d->qpos[k];
    EXPECT_NEAR(norm, 1.0, 1e-12);
    for (int i = 7; i < m->nq; ++i) EXPECT_EQ(d->qpos[i], 0.0);
    for (int i = 0; i < m->nv; ++i) EXPECT_EQ(d->qvel[i], 0.0);
    for (int i = 0; i < m->na; ++i) EXPECT_EQ(d->act[i], 0.0);
    EXPECT_EQ(d->ncon, 0) << "seed " << seed;
    // 1 cm lower would touch: the search stops at the first contact-free height.
    if (z > 0) {
      const SimState saved = task_->save_state();
      d->qpos[2] = z - 0.01;
      mj_forward(m, d);
      EXPECT_GT(d->ncon, 0) << "seed " << seed;
      task_->restore_state(saved);
    }
    if (seed == 1) {
      for (int k = 0; k < 4; ++k) first_quat[k] = d->qpos[3 + k];
    } else {
      double diff = 0;
      for (int k = 0; k < 4; ++k) diff += std::fabs(d->qpos[3 + k] - first_quat[k]);
      EXPECT_GT(diff, 1e-3) << "seed " << seed << " gave the orientation of seed 1";
    }
  }
  // Same seed, same start.
  const Eigen::VectorXd a = task_->reset(7);
  const Eigen::VectorXd b = task_->reset(7);
  EXPECT_EQ(a, b);
}

TEST_P(Quadruped, OrientationsCoverTheSphere) {
  // A uniformly random orientation starts upside down about as often as upright.
  int upside_down = 0;
  const int n = 40;
  for (int seed = 0; seed < n; ++seed) {
    task_->reset(100 + seed);
    if (task_->observation()[47] < 0) ++upside_down;
  }
  EXPECT_GT(upside_down, n / 5);
  EXPECT_LT(upside_down, n - n / 5);
}

TEST_P(Quadruped, UprightStillQuadrupedScoresHalf) {
  task_->reset(0);
  place(*task_, kIdentity);
  const Eigen::VectorXd obs = task_->observation();
  EXPECT_DOUBLE_EQ(obs[47], 1.0);  // torso_upright
  for (int i = 44; i < 47; ++i) EXPECT_NEAR(obs[i], 0.0, 1e-12);
  EXPECT_NEAR(task_->current_reward(), 0.5, 1e-12);  // upright 1, move tolerance(0) = 0.5
}

TEST_P(Quadruped, RewardFollowsUprightAndForwardSpeed) {
  task_->reset(0);
  const double v = 0.3;
  const double forward[3] = {v, 0, 0};
  place(*task_, kIdentity, forward);
  const double move = std::min(1.0, 0.5 + 0.5 * v / speed());
  EXPECT_NEAR(task_->observation()[44], v, 1e-9);
  EXPECT_NEAR(task_->current_reward(), move, 1e-9);

  // Upside down: upright 0, whatever the speed.
  const double flipped[4] = {0, 1, 0, 0};
  place(*task_, flipped, forward);
  EXPECT_NEAR(task_->observation()[47], -1.0, 1e-12);
  EXPECT_NEAR(task_->current_reward(), 0.0, 1e-12);

  // On its side (90 degrees about x): upright (1 + 0) / 2.
  const double side[4] = {std::sqrt(0.5), std::sqrt(0.5), 0, 0};
  place(*task_, side);
  EXPECT_NEAR(task_->current_reward(), 0.25, 1e-9);

  // Speed counts along the torso's own x: turned 90 degrees about z, world x motion is sideways.
  const double yawed[4] = {std::sqrt(0.5), 0, 0, std::sqrt(0.5)};
  place(*task_, yawed, forward);
  const Eigen::VectorXd obs = task_->observation();
  EXPECT_NEAR(obs[44], 0.0, 1e-9);
  EXPECT_NEAR(obs[45], -v, 1e-9);
  EXPECT_NEAR(task_->current_reward(), 0.5, 1e-9);

  // Backwards: move falls linearly to 0 one desired speed behind.
  const double backward[3] = {-speed(), 0, 0};
  place(*task_, kIdentity, backward);
  EXPECT_NEAR(task_->current_reward(), 0.0, 1e-9);
  const double fast[3] = {2 * speed(), 0, 0};
  place(*task_, kIdentity, fast);
  EXPECT_NEAR(task_->current_reward(), 1.0, 1e-9);
}

TEST_P(Quadruped, ObservationBlocksReadTheRightQuantities) {
  task_->reset(3);
  Rng rng(11);
  Eigen::VectorXd action(12);
  for (int t = 0; t < 30; ++t) {
    for (int i = 0; i < 12; ++i) action[i] = rng.uniform(-1, 1);
    task_->step(action);
  }
  const mjModel* m = task_->model();
  const mjData* d = task_->data();
  const Eigen::VectorXd obs = task_->observation();
  for (int i = 0; i < 16; ++i) {
    const int joint = 1 + i;  // hinges follow the root in leg order FL, FR, BR, BL x yaw, pitch, knee, ankle
    EXPECT_EQ(obs[i], d->qpos[m->jnt_qposadr[joint]]) << i;
    EXPECT_EQ(obs[16 + i], d->qvel[m->jnt_dofadr[joint]]) << i;
  }
  for (int i = 0; i < 12; ++i) EXPECT_EQ(obs[32 + i], d->act[i]) << i;
  auto sensor = [&](const char* name, int k) {
    const int id = mj_name2id(m, mjOBJ_SENSOR, name);
    EXPECT_GE(id, 0) << name;
    return d->sensordata[m->sensor_adr[id] + k];
  };
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(obs[44 + k], sensor("velocimeter", k));
    EXPECT_EQ(obs[48 + k], sensor("imu_accel", k));
    EXPECT_EQ(obs[51 + k], sensor("imu_gyro", k));
    EXPECT_DOUBLE_EQ(obs[54 + k], std::asinh(sensor("force_toe_front_left", k)));
    EXPECT_DOUBLE_EQ(obs[54 + 9 + k], std::asinh(sensor("force_toe_back_left", k)));
    EXPECT_DOUBLE_EQ(obs[54 + 12 + k], std::asinh(sensor("torque_toe_front_left", k)));
    EXPECT_DOUBLE_EQ(obs[54 + 21 + k], std::asinh(sensor("torque_toe_back_left", k)));
  }
  EXPECT_EQ(obs[47], d->xmat[9 * mj_name2id(m, mjOBJ_BODY, "torso") + 8]);
  // The activations follow the servo commands: after 30 steps of random actions they are not all zero.
  EXPECT_GT(obs.segment(32, 12).cwiseAbs().maxCoeff(), 1e-3);
}

TEST_P(Quadruped, ActionMapsOntoServoRanges) {
  Eigen::VectorXd action = Eigen::VectorXd::Constant(12, -1.0);
  double ctrl[12];
  task_->map_action(action, ctrl);
  EXPECT_DOUBLE_EQ(ctrl[0], -1.0);  // yaw [-1, 1]
  EXPECT_DOUBLE_EQ(ctrl[1], -1.0);  // lift [-1, 1.1]
  EXPECT_DOUBLE_EQ(ctrl[2], -0.8);  // extend [-0.8, 0.8]
  action.setOnes();
  task_->map_action(action, ctrl);
  EXPECT_DOUBLE_EQ(ctrl[1], 1.1);
  EXPECT_DOUBLE_EQ(ctrl[2], 0.8);
  action.setZero();
  task_->map_action(action, ctrl);
  EXPECT_NEAR(ctrl[1], 0.05, 1e-15);  // the middle of the lift range
  EXPECT_DOUBLE_EQ(ctrl[2], 0.0);
}

TEST_P(Quadruped, RewardStaysInUnitIntervalUnderRandomActions) {
  task_->reset(5);
  Rng rng(5);
  Eigen::VectorXd action(12);
  for (int t = 0; t < 200; ++t) {
    for (int i = 0; i < 12; ++i) action[i] = rng.uniform(-1, 1);
    const StepResult r = task_->step(action);
    ASSERT_FALSE(r.diverged) << r.divergence;
    EXPECT_GE(r.reward, 0.0);
    EXPECT_LE(r.reward, 1.0);
    EXPECT_TRUE(r.observation.allFinite());
  }
}

TEST_P(Quadruped, EpisodeLastsThousandSteps) {
  task_->reset(9);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(12);
  StepResult r;
  for (int t = 0; t < 1000; ++t) {
    r = task_->step(zero);
    ASSERT_EQ(r.time_limit, t == 999);
  }
  EXPECT_TRUE(r.done());
  EXPECT_NEAR(task_->data()->time, 20.0, 1e-9);
  EXPECT_THROW(task_->step(zero), std::logic_error);
}

TEST_P(Quadruped, DivergenceEndsTheEpisodeCleanly) {
  task_->reset(2);
  SimState s = task_->save_state();
  for (double& v : s.qvel) v = 1e30;  // finite, but far beyond anything the integrator survives
  task_->restore_state(s);
  const StepResult r = task_->step(Eigen::VectorXd::Zero(12));
  EXPECT_TRUE(r.diverged);
  EXPECT_FALSE(r.divergence.empty());
  EXPECT_TRUE(r.done());
  EXPECT_EQ(r.reward, 0.0);
  EXPECT_TRUE(r.observation.allFinite());
  EXPECT_THROW(task_->step(Eigen::VectorXd::Zero(12)), std::logic_error);
  // Usable again after a reset.
  const Eigen::VectorXd obs = task_->reset(2);
  EXPECT_TRUE(obs.allFinite());
  EXPECT_FALSE(task_->step(Eigen::VectorXd::Zero(12)).diverged);
}

TEST_P(Quadruped, SaveRestoreReplaysExactly) {
  task_->reset(4);
  Rng rng(4);
  Eigen::MatrixXd actions(12, 20);
  for (int t = 0; t < 20; ++t)
    for (int i = 0; i < 12; ++i) actions(i, t) = rng.uniform(-1, 1);
  for (int t = 0; t < 10; ++t) task_->step(actions.col(t));
  const SimState saved = task_->save_state();
  std::vector<StepResult> first;
  for (int t = 10; t < 20; ++t) first.push_back(task_->step(actions.col(t)));
  task_->restore_state(saved);
  for (int t = 10; t < 20; ++t) {
    const StepResult again = task_->step(actions.col(t));
    EXPECT_EQ(again.observation, first[t - 10].observation) << t;
    EXPECT_EQ(again.reward, first[t - 10].reward) << t;
  }
}

INSTANTIATE_TEST_SUITE_P(WalkAndRun, Quadruped, ::testing::Values("quadruped-walk", "quadruped-run"));

TEST(QuadrupedTasks, AreRegistered) {
  const std::vector<std::string> names = task_names();
  EXPECT_NE(std::find(names.begin(), names.end(), "quadruped-walk"), names.end());
  EXPECT_NE(std::find(names.begin(), names.end(), "quadruped-run"), names.end());
}

}  // namespace
}  // namespace surf
