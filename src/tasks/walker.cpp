// DMC walker-stand / walker-walk / walker-run (spec/surf.md §9.3): keep the torso high and upright, and move
// forward at the task's speed.
#include <cmath>
#include <limits>

#include "surf/common/check.h"
#include "surf/tasks/tolerance.h"
#include "tasks/mujoco_task.h"
#include "tasks/task_registry.h"

namespace surf {
namespace {

constexpr double kStandHeight = 1.2;
constexpr int kEpisodeLength = 1000;  // 25 s at a 0.025 s control step
constexpr int kSubsteps = 10;         // 0.025 s / 0.0025 s
const char* const kBodies[] = {"torso",      "right_thigh", "right_leg", "right_foot",
                               "left_thigh", "left_leg",    "left_foot"};

TaskSpec walker_spec(const std::string& name) {
  TaskSpec spec;
  spec.name = name;
  spec.domain = "walker";
  spec.obs_dim = 24;
  spec.obs_blocks = {{"orientations", 0, 14}, {"height", 14, 1}, {"velocity", 15, 9}};
  spec.episode_length = kEpisodeLength;
  spec.substeps = kSubsteps;
  return spec;
}

class WalkerTask : public MujocoTask {
 public:
  WalkerTask(const std::string& name, double move_speed)
      : MujocoTask(walker_spec(name), "walker.xml"), move_speed_(move_speed) {
    for (int i = 0; i < 7; ++i) bodies_[i] = body_id(kBodies[i]);
    torso_ = bodies_[0];
    velocity_adr_ = sensor_adr("torso_subtreelinvel");
    require(model()->nq == 9 && model()->nv == 9, "walker.xml: expected nq = nv = 9 (planar walker)");
  }

 protected:
  // dm_control's randomize_limited_and_rotational_joints: limited joints uniform in their range, the
  // unlimited root hinge uniform in [-pi, pi); the root slides stay at 0.
  void initialize_episode(Rng& rng) override {
    const mjModel* m = model();
    mjData* d = data();
    for (int j = 0; j < m->njnt; ++j) {
      const int adr = m->jnt_qposadr[j];
      if (m->jnt_limited[j])
        d->qpos[adr] = rng.uniform(m->jnt_range[2 * j], m->jnt_range[2 * j + 1]);
      else if (m->jnt_type[j] == mjJNT_HINGE)
        d->qpos[adr] = rng.uniform(-M_PI, M_PI);
    }
  }

  // orientations: (xx, xz) of each body's world rotation; height: torso z; velocity: all of qvel.
  Eigen::VectorXd compute_observation() const override {
    const mjData* d = data();
    Eigen::VectorXd obs(24);
    for (int i = 0; i < 7; ++i) {
      obs[2 * i] = d->xmat[9 * bodies_[i] + 0];
      obs[2 * i + 1] = d->xmat[9 * bodies_[i] + 2];
    }
    obs[14] = d->xpos[3 * torso_ + 2];
    for (int i = 0; i < 9; ++i) obs[15 + i] = d->qvel[i];
    return obs;
  }

  double compute_reward() const override {
    const mjData* d = data();
    const double inf = std::numeric_limits<double>::infinity();
    const double height = d->xpos[3 * torso_ + 2];
    const double upright_zz = d->xmat[9 * torso_ + 8];
    const double standing = tolerance(height, kStandHeight, inf, kStandHeight / 2);
    const double upright = (1.0 + upright_zz) / 2.0;
    const double stand = (3.0 * standing + upright) / 4.0;
    if (move_speed_ == 0.0) return stand;
    const double vx = d->sensordata[velocity_adr_];
    const double move = tolerance(vx, move_speed_, inf, move_speed_ / 2, ToleranceSigmoid::kLinear, 0.5);
    return stand * (5.0 * move + 1.0) / 6.0;
  }

 private:
  double move_speed_;
  int bodies_[7] = {0};
  int torso_ = 0;
  int velocity_adr_ = 0;
};

const TaskRegistration kStand("walker-stand",
                              [] { return std::make_unique<WalkerTask>("walker-stand", 0.0); });
const TaskRegistration kWalk("walker-walk", [] { return std::make_unique<WalkerTask>("walker-walk", 1.0); });
const TaskRegistration kRun("walker-run", [] { return std::make_unique<WalkerTask>("walker-run", 8.0); });

}  // namespace
}  // namespace surf
