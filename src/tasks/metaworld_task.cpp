#include "tasks/metaworld_task.h"

#include <algorithm>
#include <cmath>

#include "surf/common/check.h"

namespace surf {
namespace {

// mocap_quat <- (1, 0, 1, 0) normalised: 90 degrees about +y, so the hand's local x points down.
constexpr double kHalfSqrt2 = 0.70710678118654752440;
constexpr int kHandResetSteps = 50;

TaskSpec metaworld_spec(const std::string& name) {
  TaskSpec spec;
  spec.name = name;
  spec.domain = "metaworld";
  spec.obs_dim = MetaworldTask::kObsDim;
  spec.obs_blocks = {{"hand", 0, 3},          {"gripper", 3, 1},        {"object", 4, 14},
                     {"previous_frame", 18, 18}, {"goal", 36, 3}};
  spec.action_dim = 4;
  spec.actuator_names = {"mocap_dx", "mocap_dy", "mocap_dz", "gripper"};
  spec.episode_length = MetaworldTask::kEpisodeLength;
  spec.substeps = MetaworldTask::kFrameSkip;
  return spec;
}

// Turns actuation on for its lifetime: the base reset runs initialize_episode with actuation disabled, but
// Meta-world's hand reset drives the finger servos open.
class ActuationOn {
 public:
  explicit ActuationOn(mjModel* m) : m_(m), flags_(m->opt.disableflags) { m_->opt.disableflags &= ~mjDSBL_ACTUATION; }
  ~ActuationOn() { m_->opt.disableflags = flags_; }
  ActuationOn(const ActuationOn&) = delete;
  ActuationOn& operator=(const ActuationOn&) = delete;

 private:
  mjModel* m_;
  int flags_;
};

}  // namespace

MetaworldTask::MetaworldTask(const std::string& name, const std::string& model_file,
                             const Eigen::Vector3d& hand_init, const std::string& placed_body,
                             const MetaworldOptions& options)
    : MujocoTask(metaworld_spec(name), model_file), hand_init_(hand_init), options_(options) {
  mjModel* m = mutable_model();
  require(m->nmocap == 1 && m->neq == 1 && m->nu == 2, str(name, ": expected one mocap body, one weld, two servos"));
  require(m->nuserdata == mw_userdata::kSize, str(name, ": the model must declare nuserdata = ", mw_userdata::kSize));
  require(m->eq_type[0] == mjEQ_WELD, str(name, ": the equality constraint must be the mocap weld"));
  // As Meta-world: the weld drives the hand frame onto the mocap frame (identity relative pose), not onto the
  // pose the compiler found at qpos0. eq_data: anchor(3), relpos(3), relquat(4), torquescale(1).
  mjtNum* eq = m->eq_data;
  std::fill(eq, eq + mjNEQDATA, 0.0);
  eq[6] = 1.0;
  eq[10] = 1.0;
  hand_body_ = body_id("hand");
  left_pad_body_ = body_id("leftpad");
  right_pad_body_ = body_id("rightpad");
  if (!placed_body.empty()) placed_body_ = body_id(placed_body.c_str());
  left_ee_site_ = site_id("leftEndEffector");
  right_ee_site_ = site_id("rightEndEffector");
  goal_site_ = site_id("goal");
  construction_frame_.setZero();
  stale_frame_.setZero();
}

void MetaworldTask::finish_construction() {
  // The frame Meta-world computes at construction, in the qpos0 pose: the first reset's stale previous frame.
  mjData* d = data();
  mj_resetData(model(), d);
  mj_forward(model(), d);
  construction_frame_ = current_frame();
  stale_frame_ = construction_frame_;
}

int MetaworldTask::site_id(const char* name) const {
  const int id = mj_name2id(model(), mjOBJ_SITE, name);
  require(id >= 0, str(spec().name, ": the model has no site '", name, "'"));
  return id;
}

int MetaworldTask::joint_qpos_adr(const char* name) const {
  const int id = mj_name2id(model(), mjOBJ_JOINT, name);
  require(id >= 0, str(spec().name, ": the model has no joint '", name, "'"));
  return model()->jnt_qposadr[id];
}

int MetaworldTask::joint_dof_adr(const char* name) const {
  const int id = mj_name2id(model(), mjOBJ_JOINT, name);
  require(id >= 0, str(spec().name, ": the model has no joint '", name, "'"));
  return model()->jnt_dofadr[id];
}

Eigen::Vector3d MetaworldTask::site_pos(int site) const {
  const mjtNum* p = data()->site_xpos + 3 * site;
  return {p[0], p[1], p[2]};
}

Eigen::Vector3d MetaworldTask::hand() const {
  const mjtNum* p = data()->xpos + 3 * hand_body_;
  return {p[0], p[1], p[2]};
}

Eigen::Vector3d MetaworldTask::tcp() const { return 0.5 * (site_pos(left_ee_site_) + site_pos(right_ee_site_)); }

Eigen::Vector3d MetaworldTask::left_pad() const {
  const mjtNum* p = data()->xpos + 3 * left_pad_body_;
  return {p[0], p[1], p[2]};
}

Eigen::Vector3d MetaworldTask::right_pad() const {
  const mjtNum* p = data()->xpos + 3 * right_pad_body_;
  return {p[0], p[1], p[2]};
}

double MetaworldTask::finger_opening() const {
  const double distance = (site_pos(right_ee_site_) - site_pos(left_ee_site_)).norm();
  return std::clamp(distance / 0.1, 0.0, 1.0);
}

Eigen::Vector3d MetaworldTask::mocap_pos() const {
  const mjtNum* p = data()->mocap_pos;
  return {p[0], p[1], p[2]};
}

double MetaworldTask::last_grip_action() const { return user_value(mw_userdata::kAction + 3); }

Eigen::Vector3d MetaworldTask::user_vec(int offset) const {
  const mjtNum* u = data()->userdata + offset;
  return {u[0], u[1], u[2]};
}

void MetaworldTask::set_user_vec(int offset, const Eigen::Vector3d& v) {
  mjtNum* u = data()->userdata + offset;
  for (int i = 0; i < 3; ++i) u[i] = v[i];
}

double MetaworldTask::user_value(int offset) const { return data()->userdata[offset]; }
void MetaworldTask::set_user_value(int offset, double v) { data()->userdata[offset] = v; }

void MetaworldTask::set_placement(const Eigen::Vector3d& pos) {
  require(placed_body_ >= 0, str(spec().name, ": set_placement without a placed body"));
  set_user_vec(mw_userdata::kPlacement, pos);
  apply_placement();
}

void MetaworldTask::apply_placement() {
  mjModel* m = mutable_model();
  if (placed_body_ >= 0) {
    const Eigen::Vector3d p = user_vec(mw_userdata::kPlacement);
    for (int i = 0; i < 3; ++i) m->body_pos[3 * placed_body_ + i] = p[i];
  }
  // The goal site marks _target_pos (visual only).
  const Eigen::Vector3d g = target_pos();
  for (int i = 0; i < 3; ++i) m->site_pos[3 * goal_site_ + i] = g[i];
}

Eigen::Matrix<double, MetaworldTask::kFrameDim, 1> MetaworldTask::current_frame() const {
  Eigen::Matrix<double, kFrameDim, 1> f;
  f.head<3>() = hand();
  f[3] = finger_opening();
  f.tail<14>() = object_frame();
  return f;
}

void MetaworldTask::move_mocap_to(const Eigen::Vector3d& pos) {
  mjData* d = data();
  for (int i = 0; i < 3; ++i) d->mocap_pos[i] = pos[i];
  d->mocap_quat[0] = kHalfSqrt2;
  d->mocap_quat[1] = 0.0;
  d->mocap_quat[2] = kHalfSqrt2;
  d->mocap_quat[3] = 0.0;
}

Eigen::VectorXd MetaworldTask::reset(uint64_t seed) {
  // Meta-world's previous-frame slot is not reset: it keeps the frame of the last observation computed.
  if (started()) stale_frame_ = current_frame();
  return MujocoTask::reset(seed);
}

void MetaworldTask::initialize_episode(Rng& rng) {
  const mjModel* m = model();
  mjData* d = data();
  // mj_resetData zeroed userdata; the placement of the last episode is still in the model and is
  // overwritten below before anything reads it.
  {
    const ActuationOn actuation_on(mutable_model());
    for (int k = 0; k < kHandResetSteps; ++k) {
      move_mocap_to(hand_init_);
      d->ctrl[0] = -1.0;  // fingers open
      d->ctrl[1] = 1.0;
      for (int s = 0; s < kFrameSkip; ++s) mj_step(m, d);
    }
  }
  set_user_vec(mw_userdata::kInitTcp, tcp());
  place_objects(rng);
  apply_placement();
  mj_forward(m, d);
  const Eigen::Matrix<double, kFrameDim, 1> reset_frame = current_frame();
  const auto& previous = options_.fresh_previous_frame_at_reset ? reset_frame : stale_frame_;
  for (int i = 0; i < kFrameDim; ++i) d->userdata[mw_userdata::kPrevFrame + i] = previous[i];
}

void MetaworldTask::apply_action(const Eigen::Ref<const Eigen::VectorXd>& action) {
  mjData* d = data();
  // The frame of the observation before this step becomes the previous-frame slot of the next one.
  const Eigen::Matrix<double, kFrameDim, 1> before = current_frame();
  for (int i = 0; i < kFrameDim; ++i) d->userdata[mw_userdata::kPrevFrame + i] = before[i];
  double a[4];
  for (int i = 0; i < 4; ++i) a[i] = std::clamp(action[i], -1.0, 1.0);
  for (int i = 0; i < 4; ++i) d->userdata[mw_userdata::kAction + i] = a[i];
  // The mocap integrates its own previous position (not the hand's), clipped to the mocap box.
  const Eigen::Vector3d lo = mocap_low(), hi = mocap_high();
  Eigen::Vector3d target;
  for (int i = 0; i < 3; ++i) target[i] = std::clamp(d->mocap_pos[i] + a[i] * kActionScale, lo[i], hi[i]);
  move_mocap_to(target);
  d->ctrl[0] = a[3];
  d->ctrl[1] = -a[3];
}

Eigen::VectorXd MetaworldTask::compute_observation() const {
  Eigen::VectorXd obs = Eigen::VectorXd::Zero(kObsDim);
  obs.head<kFrameDim>() = current_frame();
  for (int i = 0; i < kFrameDim; ++i) obs[kFrameDim + i] = data()->userdata[mw_userdata::kPrevFrame + i];
  // obs[36:39], the goal, stays zero: SURF runs the partially observable variant.
  return obs;
}

void MetaworldTask::restore_state(const SimState& state) {
  MujocoTask::restore_state(state);
  // The base restore ran mj_forward with the model placement of whatever episode ran last; redo it with the
  // saved placement and put the solver's warm start back once more.
  apply_placement();
  mj_forward(model(), data());
  std::copy(state.qacc_warmstart.begin(), state.qacc_warmstart.end(), data()->qacc_warmstart);
}

MujocoTask::ModelUpdater MetaworldTask::model_updater() const {
  return [placed = placed_body_, goal = goal_site_](const SimState& s, mjModel* m) {
    if (static_cast<int>(s.userdata.size()) != mw_userdata::kSize) return;
    for (int i = 0; i < 3; ++i) {
      if (placed >= 0) m->body_pos[3 * placed + i] = s.userdata[mw_userdata::kPlacement + i];
      m->site_pos[3 * goal + i] = s.userdata[mw_userdata::kTarget + i];
    }
  };
}

}  // namespace surf
