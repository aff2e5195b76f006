// Internal: the shared half of the Meta-world v2 manipulation tasks (spec/metaworld-figures.md §2): a Sawyer
// arm whose hand is welded to a mocap body, a 4-dim action (mocap xyz step, gripper effort), frame skip 5 at
// 0.0025 s, 500-step episodes, Meta-world's reset sequence and its 39-dim observation. Concrete tasks
// (src/tasks/mw_*.cpp) place their objects, read their object frame and compute reward and success.
#pragma once

#include <Eigen/Core>

#include <memory>
#include <string>

#include "tasks/mujoco_task.h"

namespace surf {

// Behaviours of the original that look unintended. The defaults reproduce the original (as SURF ran it).
struct MetaworldOptions {
  // false (original): the first observation of an episode carries, in its previous-frame slot, the last
  // frame of the previous episode (at the very first reset: the frame of the model's qpos0 pose).
  // true (later Farama versions): the previous-frame slot at reset repeats the reset frame.
  bool fresh_previous_frame_at_reset = false;
};

// Where each piece of episode bookkeeping lives in mjData::userdata (the models declare nuserdata = 40), so
// that save_state()/restore_state() carry it with the physics.
namespace mw_userdata {
constexpr int kPrevFrame = 0;   // 18: the frame of the previous observation
constexpr int kInitTcp = 18;    // 3: TCP after the hand reset
constexpr int kObjInit = 21;    // 3: object start position (task-defined)
constexpr int kTarget = 24;     // 3: _target_pos
constexpr int kPlacement = 27;  // 3: the model body_pos the reset gave the task's placed body
constexpr int kAction = 30;     // 4: the last action, clipped to [-1, 1] (rewards read its gripper entry)
constexpr int kExtra = 34;      // 6: task-defined (e.g. the window handle's start)
constexpr int kSize = 40;
}  // namespace mw_userdata

class MetaworldTask : public MujocoTask {
 public:
  static constexpr int kObsDim = 39;
  static constexpr int kFrameDim = 18;
  static constexpr int kEpisodeLength = 500;
  static constexpr int kFrameSkip = 5;
  static constexpr double kActionScale = 0.01;  // metres of mocap travel per unit action per step

  // `placed_body` is the static body the reset moves by writing its model position (empty if none).
  MetaworldTask(const std::string& name, const std::string& model_file, const Eigen::Vector3d& hand_init,
                const std::string& placed_body, const MetaworldOptions& options);

  Eigen::VectorXd reset(uint64_t seed) override;
  // Also puts back the placement (model body_pos) and the goal site recorded in the state's userdata.
  void restore_state(const SimState& state) override;
  // Writes a state's placement (placed body, goal site) from its userdata into a copy of the model.
  ModelUpdater model_updater() const override;

  // World positions for tests, scripted controllers and the reward code.
  Eigen::Vector3d hand() const;  // body `hand` (obs[0:3])
  Eigen::Vector3d tcp() const;   // mean of the two fingertip sites
  Eigen::Vector3d left_pad() const;
  Eigen::Vector3d right_pad() const;
  double finger_opening() const;  // obs[3]: fingertip distance / 0.1, clipped to [0, 1]
  Eigen::Vector3d init_tcp() const { return user_vec(mw_userdata::kInitTcp); }
  Eigen::Vector3d obj_init_pos() const { return user_vec(mw_userdata::kObjInit); }
  Eigen::Vector3d target_pos() const { return user_vec(mw_userdata::kTarget); }
  Eigen::Vector3d mocap_pos() const;
  double last_grip_action() const;  // a[3] of the last step (0 right after reset)
  const Eigen::Vector3d& hand_init_pos() const { return hand_init_; }
  const MetaworldOptions& options() const { return options_; }
  // The success predicate of the current state, as the last step would have reported it; for tests.
  bool current_success() const { return compute_success(); }

  // The object part of the current frame, f[4:18] (object 1 position and quaternion, object 2 or zeros).
  virtual Eigen::Matrix<double, 14, 1> object_frame() const = 0;
  // The whole current frame f (18 values).
  Eigen::Matrix<double, kFrameDim, 1> current_frame() const;

  // Mocap box of all six tasks (spec §2.5).
  static Eigen::Vector3d mocap_low() { return {-0.5, 0.40, 0.05}; }
  static Eigen::Vector3d mocap_high() { return {0.5, 1.0, 0.5}; }

 protected:
  // Places objects and goal after the hand reset (spec §2.6 step 4): write model body positions (through
  // set_placement) and/or qpos, set the target (set_user_vec(kTarget, ...)) and obj_init_pos. Velocities of
  // the objects are zeroed and mj_forward runs afterwards.
  virtual void place_objects(Rng& rng) = 0;
  // Every concrete task calls this at the end of its constructor (it needs object_frame()).
  void finish_construction();

  void initialize_episode(Rng& rng) final;
  void apply_action(const Eigen::Ref<const Eigen::VectorXd>& action) final;
  Eigen::VectorXd compute_observation() const final;

  Eigen::Vector3d user_vec(int offset) const;
  void set_user_vec(int offset, const Eigen::Vector3d& v);
  double user_value(int offset) const;
  void set_user_value(int offset, double v);
  // Moves the placed body (model body_pos) and records the position in userdata.
  void set_placement(const Eigen::Vector3d& pos);
  Eigen::Vector3d site_pos(int site) const;
  int site_id(const char* name) const;
  int joint_qpos_adr(const char* name) const;
  int joint_dof_adr(const char* name) const;

 private:
  void apply_placement();  // model body_pos and goal site from userdata
  void move_mocap_to(const Eigen::Vector3d& pos);

  Eigen::Vector3d hand_init_;
  MetaworldOptions options_;
  int hand_body_ = -1, left_pad_body_ = -1, right_pad_body_ = -1, placed_body_ = -1;
  int left_ee_site_ = -1, right_ee_site_ = -1, goal_site_ = -1;
  Eigen::Matrix<double, kFrameDim, 1> construction_frame_;  // the frame of the qpos0 pose
  Eigen::Matrix<double, kFrameDim, 1> stale_frame_;         // carried into the next reset's observation
};

// A Meta-world task by its project name ("mw-window-open", ...) with non-default options. Throws
// std::invalid_argument for an unknown name.
std::unique_ptr<MetaworldTask> make_metaworld_task(const std::string& name, const MetaworldOptions& options = {});

}  // namespace surf
