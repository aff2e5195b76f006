#include "tasks/metaworld_scripted.h"

#include <algorithm>
#include <cmath>

#include "surf/common/check.h"
#include "surf/common/rng.h"

namespace surf {
namespace {

constexpr double kOpen = -1.0, kClose = 1.0;
constexpr double kNailStartY = 0.64;  // the hammer task's nail body at rest (spec §4.1)

double joint_value(const MetaworldTask& task, const char* joint) {
  const int id = mj_name2id(task.model(), mjOBJ_JOINT, joint);
  require(id >= 0, str(task.spec().name, ": no joint '", joint, "'"));
  return task.data()->qpos[task.model()->jnt_qposadr[id]];
}

Eigen::Vector3d body_position(const MetaworldTask& task, const char* body) {
  const int id = mj_name2id(task.model(), mjOBJ_BODY, body);
  require(id >= 0, str(task.spec().name, ": no body '", body, "'"));
  const mjtNum* p = task.data()->xpos + 3 * id;
  return {p[0], p[1], p[2]};
}

// The object point of the observation, f[4:7].
Eigen::Vector3d object_point(const MetaworldTask& task) { return task.object_frame().head<3>(); }

// The TCP moves like the hand; steering the TCP is steering the hand by the same offset.
Eigen::Vector4d move_tcp_toward(const MetaworldTask& task, const Eigen::Vector3d& goal, double grip,
                                double gain = 0.5) {
  return move_hand_toward(task.tcp(), goal, grip, gain);
}

bool near(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double tolerance) {
  return (a - b).norm() < tolerance;
}

// Window: claws closed, TCP just to -x of the handle bar at its height, then push the pane along +x.
class WindowOpenScript : public MetaworldScript {
 public:
  Eigen::Vector4d act(const MetaworldTask& task) override {
    const Eigen::Vector3d handle = object_point(task), tcp = task.tcp();
    const Eigen::Vector3d above = handle + Eigen::Vector3d(0.0, 0.0, 0.08);
    if (phase_ == 0 && near(tcp, above, 0.02)) phase_ = 1;
    if (phase_ == 1 && near(tcp, handle, 0.012)) phase_ = 2;
    if (phase_ == 0) return move_tcp_toward(task, above, kClose);
    if (phase_ == 1) return move_tcp_toward(task, handle, kClose);
    return move_tcp_toward(task, handle + Eigen::Vector3d(0.06, 0.0, 0.0), kClose);
  }
};

// Door: claws closed, hooked between the handle grip and the panel, then dragged round the hinge.
class DoorOpenScript : public MetaworldScript {
 public:
  Eigen::Vector4d act(const MetaworldTask& task) override {
    const double theta = joint_value(task, "doorjoint");
    const Eigen::Vector3d hinge = body_position(task, "door_link");
    const Eigen::Vector3d handle = object_point(task);
    // The hook point in the leaf's frame, turned by an angle a little ahead of the door's.
    auto hook_at = [&](double angle) {
      const double c = std::cos(angle), s = std::sin(angle);
      const Eigen::Vector2d local(0.37, -0.065);
      return Eigen::Vector3d(hinge.x() + c * local.x() - s * local.y(), hinge.y() + s * local.x() + c * local.y(),
                             handle.z() - 0.03);
    };
    const Eigen::Vector3d hook = hook_at(theta);
    const Eigen::Vector3d above = hook + Eigen::Vector3d(0.0, 0.0, 0.12);
    const Eigen::Vector3d tcp = task.tcp();
    if (phase_ == 0 && near(tcp, above, 0.02)) phase_ = 1;
    if (phase_ == 1 && near(tcp, hook, 0.015)) phase_ = 2;
    if (phase_ == 0) return move_tcp_toward(task, above, kClose);
    if (phase_ == 1) return move_tcp_toward(task, hook, kClose);
    const double goal_angle = std::max(theta - 0.3, -1.6);
    return move_tcp_toward(task, hook_at(goal_angle), kClose, 0.8);
  }
};

// Button: TCP in front of the cap at its height, then push along +y (the mocap runs ahead of the blocked
// hand, which presses the button past its soft limit).
class ButtonPressScript : public MetaworldScript {
 public:
  Eigen::Vector4d act(const MetaworldTask& task) override {
    const Eigen::Vector3d button = object_point(task), tcp = task.tcp();
    const Eigen::Vector3d front = button + Eigen::Vector3d(0.0, -0.12, -0.02);
    if (phase_ == 0 && near(tcp, front, 0.015)) phase_ = 1;
    if (phase_ == 0) return move_tcp_toward(task, front, kClose);
    return move_tcp_toward(task, front + Eigen::Vector3d(0.0, 0.4, 0.0), kClose);
  }
};

// Drawer: open claws straddling the handle bar from above, close on it, pull along -y.
class DrawerOpenScript : public MetaworldScript {
 public:
  Eigen::Vector4d act(const MetaworldTask& task) override {
    const Eigen::Vector3d handle = object_point(task), tcp = task.tcp();
    const Eigen::Vector3d grasp = handle + Eigen::Vector3d(0.0, 0.005, -0.03);
    const Eigen::Vector3d above = grasp + Eigen::Vector3d(0.0, 0.0, 0.12);
    if (phase_ == 0 && near(tcp, above, 0.02)) phase_ = 1;
    if (phase_ == 1 && near(tcp, grasp, 0.01)) phase_ = 2;
    if (phase_ == 2 && ++closing_steps_ > 15) phase_ = 3;
    if (phase_ == 0) return move_tcp_toward(task, above, kOpen);
    if (phase_ == 1) return move_tcp_toward(task, grasp, kOpen);
    if (phase_ == 2) return move_tcp_toward(task, grasp, kClose);
    return move_tcp_toward(task, grasp - Eigen::Vector3d(0.0, 0.25, 0.0), kClose);
  }
  void reset() override {
    MetaworldScript::reset();
    closing_steps_ = 0;
  }

 private:
  int closing_steps_ = 0;
};

// Sweep-into: open claws around the puck, close, carry it over the hole.
class SweepIntoScript : public MetaworldScript {
 public:
  Eigen::Vector4d act(const MetaworldTask& task) override {
    const Eigen::Vector3d puck = object_point(task), tcp = task.tcp();
    const Eigen::Vector3d grasp = puck + Eigen::Vector3d(0.0, 0.0, -0.015);
    const Eigen::Vector3d above = grasp + Eigen::Vector3d(0.0, 0.0, 0.1);
    if (phase_ == 0 && near(tcp, above, 0.015)) phase_ = 1;
    if (phase_ == 1 && near(tcp, grasp, 0.008)) phase_ = 2;
    if (phase_ == 2 && ++closing_steps_ > 15) phase_ = 3;
    if (phase_ == 0) return move_tcp_toward(task, above, kOpen);
    if (phase_ == 1) return move_tcp_toward(task, grasp, kOpen);
    if (phase_ == 2) return move_tcp_toward(task, grasp, kClose);
    // Carry the puck (TCP below the puck centre by the grasp offset) to the hole, just above the surface.
    const Eigen::Vector3d hole(0.0, 0.84, 0.07);
    return move_hand_toward(puck, hole, kClose);
  }
  void reset() override {
    MetaworldScript::reset();
    closing_steps_ = 0;
  }

 private:
  int closing_steps_ = 0;
};

// Hammer: grasp the handle near the head, lift the head to the nail's height in front of it, drive it along +y.
class HammerScript : public MetaworldScript {
 public:
  Eigen::Vector4d act(const MetaworldTask& task) override {
    const Eigen::Matrix<double, 14, 1> f = task.object_frame();
    const Eigen::Vector3d hammer = f.head<3>(), nail = f.segment<3>(7), tcp = task.tcp();
    const Eigen::Vector3d grasp = hammer + Eigen::Vector3d(0.10, 0.0, -0.012);
    const Eigen::Vector3d above = grasp + Eigen::Vector3d(0.0, 0.0, 0.1);
    if (phase_ == 0 && near(tcp, above, 0.015)) phase_ = 1;
    if (phase_ == 1 && near(tcp, grasp, 0.008)) phase_ = 2;
    if (phase_ == 2 && ++closing_steps_ > 20) phase_ = 3;
    if (phase_ == 0) return move_tcp_toward(task, above, kOpen);
    if (phase_ == 1) return move_tcp_toward(task, grasp, kOpen);
    if (phase_ == 2) return move_tcp_toward(task, grasp, kClose);
    // Steer by the hammer head (body x + 0.16): first in front of the nail, then through it.
    const Eigen::Vector3d head = hammer + Eigen::Vector3d(0.16, 0.0, 0.0);
    const Eigen::Vector3d ready(nail.x(), kNailStartY - 0.12, nail.z());
    if (phase_ == 3 && near(head, ready, 0.015)) phase_ = 4;
    if (phase_ == 3) {
      // Lift before moving sideways, so the head clears the table and the block.
      if (head.z() < ready.z() - 0.03) return move_hand_toward(head, {head.x(), head.y(), ready.z()}, kClose);
      return move_hand_toward(head, ready, kClose);
    }
    // Far enough for the face (head centre + 0.072) to drive the nail head to its limit, no further: pressing
    // on against the block would twist the hammer in the grasp.
    return move_hand_toward(head, {ready.x(), kNailStartY + 0.035, ready.z()}, kClose);
  }
  void reset() override {
    MetaworldScript::reset();
    closing_steps_ = 0;
  }

 private:
  int closing_steps_ = 0;
};

}  // namespace

Eigen::Vector4d move_hand_toward(const Eigen::Vector3d& hand, const Eigen::Vector3d& goal, double grip,
                                 double gain) {
  Eigen::Vector4d a;
  for (int i = 0; i < 3; ++i)
    a[i] = std::clamp(gain * (goal[i] - hand[i]) / MetaworldTask::kActionScale, -1.0, 1.0);
  a[3] = grip;
  return a;
}

std::unique_ptr<MetaworldScript> make_metaworld_script(const std::string& task_name) {
  if (task_name == "mw-window-open") return std::make_unique<WindowOpenScript>();
  if (task_name == "mw-door-open") return std::make_unique<DoorOpenScript>();
  if (task_name == "mw-button-press") return std::make_unique<ButtonPressScript>();
  if (task_name == "mw-drawer-open") return std::make_unique<DrawerOpenScript>();
  if (task_name == "mw-sweep-into") return std::make_unique<SweepIntoScript>();
  if (task_name == "mw-hammer") return std::make_unique<HammerScript>();
  throw std::invalid_argument(str("no scripted controller for task '", task_name, "'"));
}

SuccessRate measure_success(const std::string& task_name, MetaworldPolicy policy, int episodes,
                            uint64_t first_seed, bool stop_at_success) {
  const auto task = make_metaworld_task(task_name);
  const auto script = make_metaworld_script(task_name);
  Rng rng(first_seed ^ 0x5eed5eedULL);
  SuccessRate result;
  for (int e = 0; e < episodes; ++e) {
    task->reset(first_seed + static_cast<uint64_t>(e));
    script->reset();
    bool success = false;
    while (!task->episode_over()) {
      Eigen::Vector4d a;
      if (policy == MetaworldPolicy::kScripted) {
        a = script->act(*task);
      } else {
        for (int i = 0; i < 4; ++i) a[i] = rng.uniform(-1.0, 1.0);
      }
      const StepResult r = task->step(a);
      success = success || r.success;
      if (success && stop_at_success) break;
    }
    ++result.episodes;
    result.successes += success ? 1 : 0;
  }
  return result;
}

}  // namespace surf
