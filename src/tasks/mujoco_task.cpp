#include "tasks/mujoco_task.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <mutex>
#include <stdexcept>

#include "surf/common/check.h"

namespace surf {
namespace {

// MuJoCo's default warning handler appends to MUJOCO_LOG.TXT in the working directory; print instead.
// Installed only if nobody installed one before (the handler is process-wide).
void print_mujoco_warning(const char* message) { std::fprintf(stderr, "MuJoCo warning: %s\n", message); }

void install_warning_handler() {
  static std::once_flag once;
  std::call_once(once, [] {
    if (mju_user_warning == nullptr) mju_user_warning = print_mujoco_warning;
  });
}

const char* warning_name(int index) {
  switch (index) {
    case mjWARN_INERTIA:
      return "mjWARN_INERTIA (singular inertia)";
    case mjWARN_CONTACTFULL:
      return "mjWARN_CONTACTFULL (too many contacts)";
    case mjWARN_CNSTRFULL:
      return "mjWARN_CNSTRFULL (too many constraints)";
    case mjWARN_VGEOMFULL:
      return "mjWARN_VGEOMFULL (too many visual geoms)";
    case mjWARN_BADQPOS:
      return "mjWARN_BADQPOS (bad number in qpos)";
    case mjWARN_BADQVEL:
      return "mjWARN_BADQVEL (bad number in qvel)";
    case mjWARN_BADQACC:
      return "mjWARN_BADQACC (bad number in qacc)";
    case mjWARN_BADCTRL:
      return "mjWARN_BADCTRL (bad number in ctrl)";
    default:
      return "unknown MuJoCo warning";
  }
}

bool all_finite(const mjtNum* values, int n) {
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(values[i])) return false;
  return true;
}

std::vector<double> copy_of(const mjtNum* values, int n) { return std::vector<double>(values, values + n); }

// Checks one saved field against the model's size and for finiteness, before anything is written.
void check_field(const std::vector<double>& field, int expected, const char* name, const std::string& task) {
  if (static_cast<int>(field.size()) != expected)
    throw std::invalid_argument(str("restore_state(", task, "): ", name, " has ", field.size(),
                                    " entries, the model needs ", expected));
  for (size_t i = 0; i < field.size(); ++i)
    if (!std::isfinite(field[i]))
      throw std::invalid_argument(str("restore_state(", task, "): ", name, "[", i, "] is not finite"));
}

// Disables actuation in the model for its lifetime (exception-safe).
class ActuationOff {
 public:
  explicit ActuationOff(mjModel* m) : m_(m), flags_(m->opt.disableflags) {
    m_->opt.disableflags |= mjDSBL_ACTUATION;
  }
  ~ActuationOff() { m_->opt.disableflags = flags_; }
  ActuationOff(const ActuationOff&) = delete;
  ActuationOff& operator=(const ActuationOff&) = delete;

 private:
  mjModel* m_;
  int flags_;
};

}  // namespace

std::string model_dir() {
  const char* env = std::getenv("SURF_MODEL_DIR");
  if (env != nullptr && env[0] != '\0') return env;
  return SURF_MODEL_DIR_DEFAULT;
}

MjModelPtr load_model(const std::string& path) {
  install_warning_handler();
  if (!std::ifstream(path).good())
    throw std::runtime_error(str("MuJoCo model file '", path, "' does not exist or cannot be read"));
  char error[1024] = {0};
  MjModelPtr model(mj_loadXML(path.c_str(), nullptr, error, sizeof(error)));
  if (!model) throw std::runtime_error(str("MuJoCo could not load '", path, "': ", error));
  return model;
}

MujocoTask::MujocoTask(TaskSpec spec, const std::string& model_file) : spec_(std::move(spec)) {
  const std::string path =
      (!model_file.empty() && model_file[0] == '/') ? model_file : model_dir() + "/" + model_file;
  model_ = load_model(path);
  data_.reset(mj_makeData(model_.get()));
  require(data_ != nullptr, str("MuJoCo could not allocate data for '", path, "'"));
  const mjModel* m = model_.get();

  require(spec_.substeps >= 1, str(spec_.name, ": substeps must be >= 1"));
  require(spec_.episode_length >= 1, str(spec_.name, ": episode_length must be >= 1"));
  spec_.physics_timestep = m->opt.timestep;
  spec_.control_timestep = m->opt.timestep * spec_.substeps;
  if (spec_.action_dim > 0) {
    require(static_cast<int>(spec_.actuator_names.size()) == spec_.action_dim,
            str(spec_.name, ": a spec that sets action_dim must name every action entry"));
  } else {
    spec_.action_dim = m->nu;
    spec_.actuator_names.clear();
    for (int i = 0; i < m->nu; ++i) {
      const char* name = mj_id2name(m, mjOBJ_ACTUATOR, i);
      spec_.actuator_names.push_back(name != nullptr ? name : str("actuator", i));
    }
  }
  int offset = 0;
  for (const auto& block : spec_.obs_blocks) {
    require(block.offset == offset && block.size > 0,
            str(spec_.name, ": observation block '", block.name, "' does not follow the previous block"));
    offset += block.size;
  }
  require(offset == spec_.obs_dim,
          str(spec_.name, ": observation blocks cover ", offset, " of ", spec_.obs_dim));
}

void MujocoTask::require_started(const char* what) const {
  if (!started_) throw std::logic_error(str(spec_.name, ": ", what, " before the first reset()"));
}

Eigen::VectorXd MujocoTask::reset(uint64_t seed) {
  const mjModel* m = model_.get();
  mjData* d = data_.get();
  started_ = false;  // until the new initial state is known to be valid
  // As dm_control's reset_context: reset, forward, let the task initialise (it may step the physics, which
  // then starts from up-to-date kinematics), forward again; all without actuation (no meaningful control
  // yet).
  {
    const ActuationOff actuation_off(model_.get());
    mj_resetData(m, d);
    mj_forward(m, d);
    Rng rng(seed);
    initialize_episode(rng);
    mj_forward(m, d);
  }

  int none[mjNWARNING] = {0};
  const std::string warning = new_warning(none);
  if (!warning.empty() || !all_finite(d->qpos, m->nq) || !all_finite(d->qvel, m->nv))
    throw std::runtime_error(str(spec_.name, ": reset(", seed, ") gave an invalid initial state: ",
                                 warning.empty() ? "non-finite qpos/qvel" : warning));
  started_ = true;
  episode_over_ = false;
  episode_step_ = 0;
  return observation();
}

void MujocoTask::map_action(const Eigen::Ref<const Eigen::VectorXd>& action, double* ctrl) const {
  const mjModel* m = model_.get();
  for (int i = 0; i < m->nu; ++i) {
    const double a = std::clamp(action[i], -1.0, 1.0);
    if (m->actuator_ctrllimited[i]) {
      // Written as mid + half * a so that the range [-1, 1] maps exactly onto itself.
      const double lo = m->actuator_ctrlrange[2 * i], hi = m->actuator_ctrlrange[2 * i + 1];
      ctrl[i] = 0.5 * (hi + lo) + 0.5 * (hi - lo) * a;
    } else {
      ctrl[i] = a;
    }
  }
}

void MujocoTask::apply_action(const Eigen::Ref<const Eigen::VectorXd>& action) { map_action(action, data_->ctrl); }

void MujocoTask::physics_step() {
  mj_step2(model_.get(), data_.get());
  mj_step1(model_.get(), data_.get());
}

std::string MujocoTask::new_warning(const int before[mjNWARNING]) const {
  for (int i = 0; i < mjNWARNING; ++i) {
    if (i == mjWARN_VGEOMFULL) continue;  // a rendering limit, not a physics problem
    if (data_->warning[i].number > before[i]) return warning_name(i);
  }
  return "";
}

StepResult MujocoTask::step(const Eigen::Ref<const Eigen::VectorXd>& action) {
  require_started("step()");
  if (episode_over_)
    throw std::logic_error(str(spec_.name, ": step() after the episode ended; call reset()"));
  // The messages are built only on failure: this is the per-step hot path.
  if (action.size() != spec_.action_dim)
    throw std::invalid_argument(
        str(spec_.name, ": action has ", action.size(), " entries, expected ", spec_.action_dim));
  for (Eigen::Index i = 0; i < action.size(); ++i)
    if (!std::isfinite(action[i]))
      throw std::invalid_argument(str(spec_.name, ": action[", i, "] is ", action[i], " (must be finite)"));

  const mjModel* m = model_.get();
  mjData* d = data_.get();
  apply_action(action);
  int before[mjNWARNING];
  for (int i = 0; i < mjNWARNING; ++i) before[i] = d->warning[i].number;

  StepResult result;
  for (int k = 0; k < spec_.substeps && !result.diverged; ++k) {
    physics_step();
    // MuJoCo resets the data itself on a bad qpos/qvel/qacc and only leaves a warning count behind.
    result.divergence = new_warning(before);
    if (result.divergence.empty() && !(all_finite(d->qpos, m->nq) && all_finite(d->qvel, m->nv)))
      result.divergence = "non-finite qpos or qvel";
    result.diverged = !result.divergence.empty();
  }
  result.observation = compute_observation();
  if (result.observation.size() != spec_.obs_dim)
    throw std::logic_error(str(spec_.name, ": observation has ", result.observation.size(),
                               " entries, spec says ", spec_.obs_dim));
  result.reward = compute_reward();
  result.success = compute_success();
  if (!result.diverged && !(result.observation.allFinite() && std::isfinite(result.reward))) {
    result.diverged = true;
    result.divergence = "non-finite observation or reward";
  }
  if (result.diverged) {
    if (!result.observation.allFinite()) result.observation.setZero();
    result.reward = 0.0;
    result.success = false;
  }
  ++episode_step_;
  result.episode_step = episode_step_;
  result.time_limit = episode_step_ >= spec_.episode_length;
  episode_over_ = result.done();
  return result;
}

Eigen::VectorXd MujocoTask::observation() const {
  require_started("observation()");
  Eigen::VectorXd obs = compute_observation();
  if (obs.size() != spec_.obs_dim)
    throw std::logic_error(
        str(spec_.name, ": observation has ", obs.size(), " entries, spec says ", spec_.obs_dim));
  return obs;
}

SimState MujocoTask::save_state() const {
  require_started("save_state()");
  const mjModel* m = model_.get();
  const mjData* d = data_.get();
  SimState s;
  s.task = spec_.name;
  s.time = d->time;
  s.qpos = copy_of(d->qpos, m->nq);
  s.qvel = copy_of(d->qvel, m->nv);
  s.act = copy_of(d->act, m->na);
  s.ctrl = copy_of(d->ctrl, m->nu);
  s.qacc_warmstart = copy_of(d->qacc_warmstart, m->nv);
  s.qfrc_applied = copy_of(d->qfrc_applied, m->nv);
  s.xfrc_applied = copy_of(d->xfrc_applied, 6 * m->nbody);
  s.mocap_pos = copy_of(d->mocap_pos, 3 * m->nmocap);
  s.mocap_quat = copy_of(d->mocap_quat, 4 * m->nmocap);
  s.userdata = copy_of(d->userdata, m->nuserdata);
  s.sensordata = copy_of(d->sensordata, m->nsensordata);
  s.episode_step = episode_step_;
  s.episode_over = episode_over_;
  return s;
}

void MujocoTask::restore_state(const SimState& s) {
  const mjModel* m = model_.get();
  mjData* d = data_.get();
  const std::string& n = spec_.name;
  if (s.task != n)
    throw std::invalid_argument(
        str("restore_state: the state belongs to task '", s.task, "', this task is '", n, "'"));
  if (!std::isfinite(s.time)) throw std::invalid_argument(str("restore_state(", n, "): time is not finite"));
  if (s.episode_step < 0 || s.episode_step > spec_.episode_length)
    throw std::invalid_argument(str("restore_state(", n, "): episode_step ", s.episode_step, " outside [0, ",
                                    spec_.episode_length, "]"));
  check_field(s.qpos, m->nq, "qpos", n);
  check_field(s.qvel, m->nv, "qvel", n);
  check_field(s.act, m->na, "act", n);
  check_field(s.ctrl, m->nu, "ctrl", n);
  check_field(s.qacc_warmstart, m->nv, "qacc_warmstart", n);
  check_field(s.qfrc_applied, m->nv, "qfrc_applied", n);
  check_field(s.xfrc_applied, 6 * m->nbody, "xfrc_applied", n);
  check_field(s.mocap_pos, 3 * m->nmocap, "mocap_pos", n);
  check_field(s.mocap_quat, 4 * m->nmocap, "mocap_quat", n);
  check_field(s.userdata, m->nuserdata, "userdata", n);
  check_field(s.sensordata, m->nsensordata, "sensordata", n);

  d->time = s.time;
  std::copy(s.qpos.begin(), s.qpos.end(), d->qpos);
  std::copy(s.qvel.begin(), s.qvel.end(), d->qvel);
  std::copy(s.act.begin(), s.act.end(), d->act);
  std::copy(s.ctrl.begin(), s.ctrl.end(), d->ctrl);
  std::copy(s.qfrc_applied.begin(), s.qfrc_applied.end(), d->qfrc_applied);
  std::copy(s.xfrc_applied.begin(), s.xfrc_applied.end(), d->xfrc_applied);
  std::copy(s.mocap_pos.begin(), s.mocap_pos.end(), d->mocap_pos);
  std::copy(s.mocap_quat.begin(), s.mocap_quat.end(), d->mocap_quat);
  std::copy(s.userdata.begin(), s.userdata.end(), d->userdata);
  std::copy(s.qacc_warmstart.begin(), s.qacc_warmstart.end(), d->qacc_warmstart);
  // Recompute every derived quantity, then put back the warm start the forward pass overwrote: the next
  // step's constraint solve starts from it.
  mj_forward(m, d);
  std::copy(s.qacc_warmstart.begin(), s.qacc_warmstart.end(), d->qacc_warmstart);
  // Position- and velocity-stage sensors come out of mj_forward as in the original run (and follow an edited
  // qpos/qvel); acceleration-stage ones were computed before the last integration, so they are put back.
  for (int i = 0; i < m->nsensor; ++i) {
    if (m->sensor_needstage[i] != mjSTAGE_ACC) continue;
    const int adr = m->sensor_adr[i];
    std::copy(s.sensordata.begin() + adr, s.sensordata.begin() + adr + m->sensor_dim[i], d->sensordata + adr);
  }
  started_ = true;
  episode_step_ = s.episode_step;
  episode_over_ = s.episode_over;
}

std::vector<BodyPose> MujocoTask::body_poses() const {
  require_started("body_poses()");
  const mjModel* m = model_.get();
  const mjData* d = data_.get();
  std::vector<BodyPose> poses(m->nbody > 0 ? m->nbody - 1 : 0);
  for (int b = 1; b < m->nbody; ++b) {  // body 0 is the world itself
    BodyPose& pose = poses[b - 1];
    const char* name = mj_id2name(m, mjOBJ_BODY, b);
    pose.name = (name != nullptr && name[0] != '\0') ? name : str("body", b);
    std::copy_n(d->xpos + 3 * b, 3, pose.position.begin());
    std::copy_n(d->xquat + 4 * b, 4, pose.orientation.begin());
  }
  return poses;
}

int MujocoTask::body_id(const char* name) const {
  const int id = mj_name2id(model_.get(), mjOBJ_BODY, name);
  require(id >= 0, str(spec_.name, ": the model has no body '", name, "'"));
  return id;
}

int MujocoTask::sensor_adr(const char* name) const {
  const int id = mj_name2id(model_.get(), mjOBJ_SENSOR, name);
  require(id >= 0, str(spec_.name, ": the model has no sensor '", name, "'"));
  return model_->sensor_adr[id];
}

}  // namespace surf
