// DMC quadruped-walk / quadruped-run (spec/surf.md §9.5): stay upright and move forward (along the torso's
// own x axis) at the task's speed. Models: quadruped.xml (walk floor) and quadruped_run.xml (run floor).
#include <cmath>
#include <limits>
#include <stdexcept>

#include "surf/common/check.h"
#include "surf/tasks/tolerance.h"
#include "tasks/mujoco_task.h"
#include "tasks/task_registry.h"

namespace surf {
namespace {

constexpr int kEpisodeLength = 1000;  // 20 s at a 0.02 s control step
constexpr int kSubsteps = 4;          // 0.02 s / 0.005 s
constexpr int kHinges = 16;
constexpr int kActuators = 12;
constexpr double kHeightStep = 0.01;  // the initial torso height search raises by 1 cm per try
constexpr int kMaxHeightTries = 10000;
const char* const kForceTorqueSensors[8] = {
    "force_toe_front_left",  "force_toe_front_right",  "force_toe_back_right",  "force_toe_back_left",
    "torque_toe_front_left", "torque_toe_front_right", "torque_toe_back_right", "torque_toe_back_left"};

TaskSpec quadruped_spec(const std::string& name) {
  TaskSpec spec;
  spec.name = name;
  spec.domain = "quadruped";
  spec.obs_dim = 78;
  spec.obs_blocks = {{"egocentric_state", 0, 44},
                     {"torso_velocity", 44, 3},
                     {"torso_upright", 47, 1},
                     {"imu", 48, 6},
                     {"force_torque", 54, 24}};
  spec.episode_length = kEpisodeLength;
  spec.substeps = kSubsteps;
  return spec;
}

class QuadrupedTask : public MujocoTask {
 public:
  QuadrupedTask(const std::string& name, const std::string& model_file, double desired_speed)
      : MujocoTask(quadruped_spec(name), model_file), desired_speed_(desired_speed) {
    const mjModel* m = model();
    require(m->nq == 23 && m->nv == 22 && m->nu == kActuators && m->na == kActuators,
            str(model_file,
                ": expected nq 23, nv 22, nu = na = 12 (free root, 16 hinges, 12 filtered servos), got nq ",
                m->nq, ", nv ", m->nv, ", nu ", m->nu, ", na ", m->na));
    require(m->jnt_type[0] == mjJNT_FREE, str(model_file, ": joint 0 must be the free root joint"));
    for (int j = 1; j < m->njnt; ++j)
      require(m->jnt_type[j] == mjJNT_HINGE, str(model_file, ": joint ", j, " is not a hinge"));
    torso_ = body_id("torso");
    velocimeter_adr_ = sensor_adr("velocimeter");
    accelerometer_adr_ = sensor_adr("imu_accel");
    gyro_adr_ = sensor_adr("imu_gyro");
    for (int i = 0; i < 8; ++i) force_torque_adr_[i] = sensor_adr(kForceTorqueSensors[i]);
  }

 protected:
  // dm_control's Move.initialize_episode: a uniformly random orientation (normalised 4-D Gaussian, so it may
  // start upside down), joints at 0, and the torso lowered to the floor then raised 1 cm at a time until no
  // geom touches anything. Every try starts from a reset, as dm_control's reset_context does.
  void initialize_episode(Rng& rng) override {
    const mjModel* m = model();
    mjData* d = data();
    double quat[4];
    double norm = 0;
    do {
      norm = 0;
      for (double& q : quat) {
        q = rng.normal();
        norm += q * q;
      }
    } while (norm == 0.0);
    norm = std::sqrt(norm);
    for (double& q : quat) q /= norm;

    for (int attempt = 0; attempt <= kMaxHeightTries; ++attempt) {
      mj_resetData(m, d);
      d->qpos[0] = 0.0;
      d->qpos[1] = 0.0;
      d->qpos[2] = attempt * kHeightStep;
      for (int k = 0; k < 4; ++k) d->qpos[3 + k] = quat[k];
      mj_forward(m, d);
      if (d->ncon == 0) return;
    }
    throw std::runtime_error(str(spec().name, ": found no contact-free initial height in ", kMaxHeightTries,
                                 " tries of ", kHeightStep, " m"));
  }

  // egocentric_state (hinge qpos, hinge qvel, actuator activations), torso_velocity (velocimeter, torso
  // frame), torso_upright (world z of the torso's z axis), imu (accelerometer, gyro), force_torque (arcsinh
  // of the toe force sensors then the toe torque sensors).
  Eigen::VectorXd compute_observation() const override {
    const mjData* d = data();
    Eigen::VectorXd obs(78);
    int k = 0;
    for (int i = 0; i < kHinges; ++i) obs[k++] = d->qpos[7 + i];
    for (int i = 0; i < kHinges; ++i) obs[k++] = d->qvel[6 + i];
    for (int i = 0; i < kActuators; ++i) obs[k++] = d->act[i];
    for (int i = 0; i < 3; ++i) obs[k++] = d->sensordata[velocimeter_adr_ + i];
    obs[k++] = upright_zz();
    for (int i = 0; i < 3; ++i) obs[k++] = d->sensordata[accelerometer_adr_ + i];
    for (int i = 0; i < 3; ++i) obs[k++] = d->sensordata[gyro_adr_ + i];
    for (int s = 0; s < 8; ++s)
      for (int i = 0; i < 3; ++i) obs[k++] = std::asinh(d->sensordata[force_torque_adr_[s] + i]);
    return obs;
  }

  // upright = (1 + R_zz) / 2 (tolerance with bounds (1, inf), margin 2, linear, 0);
  // move = tolerance(v_x, (speed, inf), margin speed, linear, 0.5); reward = upright * move.
  double compute_reward() const override {
    const double inf = std::numeric_limits<double>::infinity();
    const double upright = tolerance(upright_zz(), 1.0, inf, 2.0, ToleranceSigmoid::kLinear, 0.0);
    const double vx = data()->sensordata[velocimeter_adr_];
    const double move = tolerance(vx, desired_speed_, inf, desired_speed_, ToleranceSigmoid::kLinear, 0.5);
    return upright * move;
  }

 private:
  double upright_zz() const { return data()->xmat[9 * torso_ + 8]; }

  double desired_speed_;
  int torso_ = 0;
  int velocimeter_adr_ = 0;
  int accelerometer_adr_ = 0;
  int gyro_adr_ = 0;
  int force_torque_adr_[8] = {0};
};

const TaskRegistration kWalk("quadruped-walk", [] {
  return std::make_unique<QuadrupedTask>("quadruped-walk", "quadruped.xml", 0.5);
});
const TaskRegistration kRun("quadruped-run", [] {
  return std::make_unique<QuadrupedTask>("quadruped-run", "quadruped_run.xml", 5.0);
});

}  // namespace
}  // namespace surf
