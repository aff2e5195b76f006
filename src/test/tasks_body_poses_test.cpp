// Task::body_poses(): one world pose per model body (without the world body), from the current state, so
// that the simulator node can publish them as tf frames.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "surf/common/rng.h"
#include "surf/tasks/task.h"
#include "tasks/mujoco_task.h"
#include "fake_task.h"

namespace surf {
namespace {

const BodyPose& find_pose(const std::vector<BodyPose>& poses, const std::string& name) {
  for (const auto& p : poses)
    if (p.name == name) return p;
  throw std::runtime_error("no pose for body " + name);
}

Eigen::VectorXd random_action(Rng& rng, int dim) {
  Eigen::VectorXd a(dim);
  for (int i = 0; i < dim; ++i) a[i] = rng.uniform(-1.0, 1.0);
  return a;
}

TEST(BodyPoses, NamesAndOrderAreTheModelsBodiesForEveryTask) {
  for (const std::string& name : task_names()) {
    const auto task = make_task(name);
    const auto* mujoco = dynamic_cast<const MujocoTask*>(task.get());
    ASSERT_NE(mujoco, nullptr) << name;
    task->reset(1);
    const auto poses = task->body_poses();
    const mjModel* m = mujoco->model();
    ASSERT_EQ(static_cast<int>(poses.size()), m->nbody - 1) << name;
    for (int b = 1; b < m->nbody; ++b) {
      const char* model_name = mj_id2name(m, mjOBJ_BODY, b);
      ASSERT_NE(model_name, nullptr) << name << " body " << b;
      EXPECT_EQ(poses[b - 1].name, model_name) << name;
    }
    for (const auto& p : poses) EXPECT_NE(p.name, "world") << name;
  }
}

TEST(BodyPoses, QuaternionsAreUnitAndAgreeWithTheRotationMatrices) {
  for (const std::string& name : task_names()) {
    const auto task = make_task(name);
    const auto* mujoco = dynamic_cast<const MujocoTask*>(task.get());
    task->reset(2);
    Rng rng(3);
    for (int i = 0; i < 30; ++i) task->step(random_action(rng, task->spec().action_dim));
    const auto poses = task->body_poses();
    for (size_t k = 0; k < poses.size(); ++k) {
      const auto& q = poses[k].orientation;
      const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
      EXPECT_NEAR(norm, 1.0, 1e-9) << name << " " << poses[k].name;
      // The rotation of the quaternion must be MuJoCo's xmat of the body (row-major).
      double mat[9];
      const mjtNum quat[4] = {q[0], q[1], q[2], q[3]};
      mju_quat2Mat(mat, quat);
      const mjtNum* xmat = mujoco->data()->xmat + 9 * (k + 1);
      for (int j = 0; j < 9; ++j) EXPECT_NEAR(mat[j], xmat[j], 1e-9) << name << " " << poses[k].name;
      for (double x : poses[k].position) EXPECT_TRUE(std::isfinite(x)) << name;
    }
  }
}

TEST(BodyPoses, TorsoFollowsTheWalkerAsItFalls) {
  const auto task = make_task("walker-walk");
  const Eigen::VectorXd start = task->reset(4);
  const int height = task->spec().block("height").offset;
  const double z0 = find_pose(task->body_poses(), "torso").position[2];
  EXPECT_DOUBLE_EQ(z0, start[height]);  // the observation's height is the torso's world z
  const Eigen::VectorXd limp = Eigen::VectorXd::Zero(task->spec().action_dim);
  Eigen::VectorXd obs;
  for (int i = 0; i < 200; ++i) obs = task->step(limp).observation;
  const BodyPose torso = find_pose(task->body_poses(), "torso");
  EXPECT_DOUBLE_EQ(torso.position[2], obs[height]);
  EXPECT_LT(torso.position[2], z0 - 0.3) << "an unactuated walker should collapse";
}

TEST(BodyPoses, RestoredStateGivesThePosesOfTheSavedOne) {
  const auto task = make_task("cheetah-run");
  task->reset(5);
  Rng rng(6);
  for (int i = 0; i < 20; ++i) task->step(random_action(rng, task->spec().action_dim));
  const SimState saved = task->save_state();
  const auto before = task->body_poses();
  for (int i = 0; i < 20; ++i) task->step(random_action(rng, task->spec().action_dim));
  const auto moved = task->body_poses();
  EXPECT_NE(moved[0].position, before[0].position);
  task->restore_state(saved);
  const auto after = task->body_poses();
  ASSERT_EQ(after.size(), before.size());
  for (size_t k = 0; k < before.size(); ++k) {
    EXPECT_EQ(after[k].name, before[k].name);
    EXPECT_EQ(after[k].position, before[k].position) << before[k].name;
    EXPECT_EQ(after[k].orientation, before[k].orientation) << before[k].name;
  }
}

TEST(BodyPoses, BeforeResetIsAnError) {
  const auto task = make_task("walker-stand");
  EXPECT_THROW(task->body_poses(), std::logic_error);
}

// A task without a simulation behind it: the interface's default says so instead of returning nothing.
class NoBodies : public EmptyTask {
 public:
  NoBodies() : EmptyTask("no-bodies") {}
};

TEST(BodyPoses, TaskWithoutBodiesSaysSo) {
  NoBodies task;
  try {
    task.body_poses();
    FAIL() << "no exception";
  } catch (const std::logic_error& e) {
    EXPECT_NE(std::string(e.what()).find("no-bodies"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace surf
