// Internal: the MuJoCo half of every task. Owns the model and data, steps the physics the way dm_control
// does, checks actions, detects divergence and saves/restores the exact state. Concrete tasks (walker,
// cheetah, quadruped) only say how to randomise the initial state and how to read observation and reward.
#pragma once

#include <mujoco/mujoco.h>

#include <functional>
#include <memory>
#include <string>

#include "surf/common/rng.h"
#include "surf/tasks/task.h"

namespace surf {

struct MjModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct MjDataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};
using MjModelPtr = std::unique_ptr<mjModel, MjModelDeleter>;
using MjDataPtr = std::unique_ptr<mjData, MjDataDeleter>;

// The folder model files are read from: $SURF_MODEL_DIR if set and non-empty, else SURF_MODEL_DIR_DEFAULT.
std::string model_dir();
// Compiles an MJCF file; throws std::runtime_error with MuJoCo's error text and the path when it fails.
MjModelPtr load_model(const std::string& path);

class MujocoTask : public Task {
 public:
  // `spec` supplies name, domain, obs layout, episode length and substeps; physics timestep, control
  // timestep, action dim and actuator names are filled in from the model. A task whose action is not one
  // entry per actuator (the mocap-driven Meta-world tasks) sets action_dim and actuator_names itself. `model_file` is relative to
  // model_dir() unless absolute. Throws if the model does not load or the obs blocks do not tile [0,
  // obs_dim).
  MujocoTask(TaskSpec spec, const std::string& model_file);

  const TaskSpec& spec() const override { return spec_; }
  Eigen::VectorXd reset(uint64_t seed) override;
  StepResult step(const Eigen::Ref<const Eigen::VectorXd>& action) override;
  Eigen::VectorXd observation() const override;
  SimState save_state() const override;
  void restore_state(const SimState& state) override;
  int episode_step() const override { return episode_step_; }
  bool episode_over() const override { return episode_over_; }
  // From d->xpos / d->xquat, which the position stage keeps current after every reset/step/restore.
  std::vector<BodyPose> body_poses() const override;

  // For the renderer and tests. The data is kept consistent with qpos/qvel (position and velocity stages
  // are up to date after every reset/step/restore).
  const mjModel* model() const { return model_.get(); }
  mjData* data() { return data_.get(); }
  const mjData* data() const { return data_.get(); }
  bool started() const { return started_; }

  // For a renderer drawing saved states on its own copy of the model: a self-contained function that writes
  // the parts of a state that live in the model (Meta-world's per-episode placement of static bodies) into
  // that copy. Empty (the default) for tasks whose states are all in mjData.
  using ModelUpdater = std::function<void(const SimState&, mjModel*)>;
  virtual ModelUpdater model_updater() const { return {}; }

  // The reward of the current state as the last step would have reported it; for tests of known states.
  double current_reward() const { return compute_reward(); }

  // The control written to d->ctrl for an action in [-1, 1]^nu (clipped), as dmc2gym maps it; exposed for
  // tests.
  void map_action(const Eigen::Ref<const Eigen::VectorXd>& action, double* ctrl) const;

 protected:
  // Sets the initial state after mj_resetData (qpos, qvel, ...). May step the physics (cheetah settles).
  virtual void initialize_episode(Rng& rng) = 0;
  // The observation of the current data; must have spec().obs_dim entries.
  virtual Eigen::VectorXd compute_observation() const = 0;
  // The reward of the current data.
  virtual double compute_reward() const = 0;
  // Task-defined success of the current data; none for the DMC tasks.
  virtual bool compute_success() const { return false; }
  // Writes a checked, finite action into the simulation before the physics steps of step(). The default maps
  // it onto the actuator controls (map_action); mocap-driven tasks move their mocap body instead.
  virtual void apply_action(const Eigen::Ref<const Eigen::VectorXd>& action);

  // One physics step as dm_control's legacy step: mj_step2 (finishing the step started by the last mj_step1),
  // then mj_step1 so positions, velocities and their sensors match the new state.
  void physics_step();
  // Helpers for subclasses.
  int body_id(const char* name) const;
  int sensor_adr(const char* name) const;
  mjModel* mutable_model() { return model_.get(); }

 private:
  void require_started(const char* what) const;
  // A physics warning raised since `before` (a copy of d->warning counts), as text; empty when none.
  std::string new_warning(const int before[mjNWARNING]) const;

  TaskSpec spec_;
  MjModelPtr model_;
  MjDataPtr data_;
  bool started_ = false;
  bool episode_over_ = false;
  int episode_step_ = 0;
};

}  // namespace surf
