// Scripted controllers for the Meta-world tasks (approach, grasp or push, move to the goal), written for this
// project; and the success-rate measurement that tests and `scripts/bench tasks` share.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <string>

#include "tasks/metaworld_task.h"

namespace surf {

// One task's controller. It reads the task's state (positions of hand, TCP and objects, joint values), keeps
// its own phase, and returns the next action. Call reset() at every episode start.
class MetaworldScript {
 public:
  virtual ~MetaworldScript() = default;
  virtual void reset() { phase_ = 0; }
  virtual Eigen::Vector4d act(const MetaworldTask& task) = 0;

 protected:
  int phase_ = 0;
};

// The scripted controller of a Meta-world task by its project name; throws std::invalid_argument for a task
// without one.
std::unique_ptr<MetaworldScript> make_metaworld_script(const std::string& task_name);

// Moves the hand toward `goal`: the action whose mocap step is `gain` times the hand's error (in units of
// the 1 cm action scale), clipped to [-1, 1], with gripper effort `grip`.
Eigen::Vector4d move_hand_toward(const Eigen::Vector3d& hand, const Eigen::Vector3d& goal, double grip,
                                 double gain = 0.5);

enum class MetaworldPolicy { kScripted, kRandom };

struct SuccessRate {
  int episodes = 0;
  int successes = 0;  // episodes with success at any step (SURF's episode success)
  double rate() const { return episodes > 0 ? static_cast<double>(successes) / episodes : 0.0; }
};

// Runs `episodes` full episodes (seeds first_seed, first_seed + 1, ...) of `task_name` under the policy;
// the random policy draws uniform actions in [-1, 1]^4 from its own seeded stream. stop_at_success ends an
// episode at its first success (Meta-world's test does so; the rate is the same).
SuccessRate measure_success(const std::string& task_name, MetaworldPolicy policy, int episodes,
                            uint64_t first_seed, bool stop_at_success = true);

}  // namespace surf
