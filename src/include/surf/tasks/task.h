// The environment interface the agent, the loop and the simulator node see: a control task with a fixed
// observation layout, actions in [-1, 1], a time limit, and exact save/restore of the simulation state.
// No MuJoCo types here (spec/surf.md §8-9; docs/tasks.md).
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace surf {

// A named contiguous slice of the observation vector, e.g. {"height", 14, 1}.
struct ObsBlock {
  std::string name;
  int offset = 0;
  int size = 0;
};

// What a task looks like from outside. Fixed for the lifetime of a task object.
struct TaskSpec {
  std::string name;    // "walker-walk"
  std::string domain;  // "walker" (the model file is <domain>.xml unless the task says otherwise)
  int obs_dim = 0;
  std::vector<ObsBlock> obs_blocks;  // in order, covering [0, obs_dim) exactly
  int action_dim = 0;
  std::vector<std::string> actuator_names;  // one per action entry, in action order
  int episode_length = 1000;                // control steps per episode (time limit / control timestep)
  double physics_timestep = 0.0;            // seconds per physics step
  int substeps = 1;                         // physics steps per control step
  double control_timestep = 0.0;            // physics_timestep * substeps

  // The block called `name`; throws std::invalid_argument listing the block names when there is none.
  const ObsBlock& block(const std::string& name) const;
};

// The outcome of one control step.
struct StepResult {
  Eigen::VectorXd observation;  // after the step (zeros if the simulation diverged to non-finite values)
  double reward = 0.0;      // the task's reward for this step, in [0, 1] for the DMC tasks (0 if diverged)
  bool success = false;     // task-defined success; the DMC tasks have none and always report false
  bool time_limit = false;  // this was the episode's last step (step episode_length)
  bool diverged = false;    // the physics blew up during this step; the episode is over
  std::string divergence;   // why (MuJoCo warning name or the non-finite field), empty unless diverged
  int episode_step = 0;     // control steps taken in this episode, including this one

  // The episode is over: either the time limit or a divergence. Call reset() before stepping again.
  bool done() const { return time_limit || diverged; }
};

// Everything that determines the future of a MuJoCo simulation (MuJoCo 2.2 has no mj_getState), plus the
// task's episode bookkeeping. Restoring it and applying the same actions reproduces observations and rewards
// bit for bit. Plain data: copy, store or send it freely; it is only valid for a task of the same name.
struct SimState {
  std::string task;  // the task name the state belongs to (checked on restore)
  double time = 0.0;
  std::vector<double> qpos, qvel, act, ctrl;
  std::vector<double> qacc_warmstart;  // the constraint solver's warm start (affects the next step)
  // User-applied forces: zero in the tasks, kept so that a state with applied forces also replays exactly.
  std::vector<double> qfrc_applied, xfrc_applied;
  std::vector<double> mocap_pos, mocap_quat, userdata;
  std::vector<double> sensordata;  // so that acceleration-stage sensors read as before the save
  int episode_step = 0;            // control steps taken in the episode when saved
  bool episode_over = false;       // the episode had ended (time limit or divergence) when saved
};

// The world pose of one rigid body of the simulation (e.g. for tf frames or visualisation). Plain arrays
// rather than fixed-size Eigen types, so the struct has no alignment needs across library boundaries.
struct BodyPose {
  std::string name;                               // the body's name in the model ("body<id>" if it has none)
  std::array<double, 3> position{};               // world position of the body frame [m]
  std::array<double, 4> orientation{1, 0, 0, 0};  // world orientation, unit quaternion (w, x, y, z)
};

// An episodic control task. Not thread-safe: use one object per thread.
class Task {
 public:
  virtual ~Task() = default;

  virtual const TaskSpec& spec() const = 0;

  // Starts an episode whose random initial state is fully determined by `seed`; returns the first
  // observation.
  virtual Eigen::VectorXd reset(uint64_t seed) = 0;

  // Advances one control step. Action entries are in [-1, 1] and mapped linearly onto each actuator's
  // control range. Throws std::invalid_argument for a wrong size or a NaN/Inf entry (the state is unchanged);
  // finite entries outside [-1, 1] are clipped. Throws std::logic_error before the first reset() or after the
  // episode is over. A diverging simulation is not an exception: it is reported in the result (diverged,
  // done()) and the task is usable again after reset().
  virtual StepResult step(const Eigen::Ref<const Eigen::VectorXd>& action) = 0;

  // step(action) in two halves, so that the caller can work while the step is computed elsewhere (a simulator
  // in another process: the agent's SAC update overlaps the round trip). start_step() then finish_step() gives
  // exactly step(action); nothing else may be called in between. This default computes the whole step in
  // finish_step(), so in-process tasks do what they always did (its errors are thrown there); a second
  // start_step() before finish_step(), or finish_step() alone, is a std::logic_error.
  virtual void start_step(const Eigen::Ref<const Eigen::VectorXd>& action);
  virtual StepResult finish_step();

  // The observation of the current state (after reset/step/restore_state); throws std::logic_error before
  // reset.
  virtual Eigen::VectorXd observation() const = 0;

  // Exact snapshot of the simulation; throws std::logic_error before reset.
  virtual SimState save_state() const = 0;
  // Returns the simulation to a snapshot of this task (same name, same sizes, finite values), or throws
  // std::invalid_argument naming the mismatch (the current state is then unchanged).
  virtual void restore_state(const SimState& state) = 0;

  // Control steps taken in the current episode (0 right after reset).
  virtual int episode_step() const = 0;
  // True once the current episode has ended (time limit or divergence), until the next reset.
  virtual bool episode_over() const = 0;

  // The world pose of every body of the current state (after reset/step/restore_state), in model order,
  // without the fixed world body. Throws std::logic_error before reset, and for a task without bodies (this
  // default, for tasks that are not MuJoCo simulations).
  virtual std::vector<BodyPose> body_poses() const;

 private:
  Eigen::VectorXd started_action_;  // the default start_step()'s action
  bool step_started_ = false;
};

// The known task names: "walker-stand", "walker-walk", "walker-run", "cheetah-run", and whichever others are
// compiled into the library (e.g. "quadruped-walk"), sorted.
std::vector<std::string> task_names();

// A new task by name, loading its model file from $SURF_MODEL_DIR (or the build's default model folder).
// Throws std::invalid_argument listing the known names for an unknown name, std::runtime_error (with MuJoCo's
// message and the path) when the model file does not load.
std::unique_ptr<Task> make_task(const std::string& name);

}  // namespace surf
