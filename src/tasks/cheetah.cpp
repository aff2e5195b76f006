// DMC cheetah-run (spec/surf.md §9.4): run forward; the reward grows linearly with speed up to 10 m/s.
#include <limits>

#include "surf/common/check.h"
#include "surf/tasks/tolerance.h"
#include "tasks/mujoco_task.h"
#include "tasks/task_registry.h"

namespace surf {
namespace {

constexpr double kRunSpeed = 10.0;
constexpr int kEpisodeLength = 1000;  // 10 s at a 0.01 s control step
constexpr int kSettleSteps = 200;     // physics steps with zero control before the episode starts

TaskSpec cheetah_spec() {
  TaskSpec spec;
  spec.name = "cheetah-run";
  spec.domain = "cheetah";
  spec.obs_dim = 17;
  spec.obs_blocks = {{"position", 0, 8}, {"velocity", 8, 9}};
  spec.episode_length = kEpisodeLength;
  spec.substeps = 1;
  return spec;
}

class CheetahTask : public MujocoTask {
 public:
  CheetahTask() : MujocoTask(cheetah_spec(), "cheetah.xml") {
    velocity_adr_ = sensor_adr("torso_subtreelinvel");
    require(model()->nq == 9 && model()->nv == 9 && model()->njnt == 9,
            "cheetah.xml: expected nq = nv = njnt = 9 (planar cheetah, one dof per joint)");
  }

 protected:
  // Limited joints uniform in their range, then let the body fall and settle for 2 s; the clock restarts.
  void initialize_episode(Rng& rng) override {
    const mjModel* m = model();
    mjData* d = data();
    for (int j = 0; j < m->njnt; ++j)
      if (m->jnt_limited[j])
        d->qpos[m->jnt_qposadr[j]] = rng.uniform(m->jnt_range[2 * j], m->jnt_range[2 * j + 1]);
    mj_forward(m, d);
    for (int k = 0; k < kSettleSteps; ++k) physics_step();
    d->time = 0.0;
  }

  // position: qpos without rootx (the reward, not the policy, needs the absolute x); velocity: all of qvel.
  Eigen::VectorXd compute_observation() const override {
    const mjData* d = data();
    Eigen::VectorXd obs(17);
    for (int i = 0; i < 8; ++i) obs[i] = d->qpos[1 + i];
    for (int i = 0; i < 9; ++i) obs[8 + i] = d->qvel[i];
    return obs;
  }

  double compute_reward() const override {
    const double vx = data()->sensordata[velocity_adr_];
    return tolerance(vx, kRunSpeed, std::numeric_limits<double>::infinity(), kRunSpeed,
                     ToleranceSigmoid::kLinear, 0.0);
  }

 private:
  int velocity_adr_ = 0;
};

const TaskRegistration kRun("cheetah-run", [] { return std::make_unique<CheetahTask>(); });

}  // namespace
}  // namespace surf
