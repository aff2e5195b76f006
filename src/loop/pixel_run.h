// Private to the loop module: the parts of a pixel run (observation = pixels; docs/pixels.md) that an
// Experiment holds instead of SAC and its state replay: the rendered task, the DrQ-v2 agent, the uint8 frame
// replay and the RNG that draws its minibatches; with their checkpoint files.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "surf/common/rng.h"
#include "surf/loop/experiment_config.h"
#include "surf/render/pixel_observation.h"
#include "surf/rl/drqv2.h"
#include "surf/rl/frame_replay.h"

namespace surf {

// The DrQ-v2 configuration of a pixel run (spec/pixels.md §2): uniform actions before schedule.seed_steps.
rl::DrqV2Config drqv2_config(const ExperimentConfig& config, int action_dim);
PixelOptions pixel_options(const ExperimentConfig& config);

class PixelRun {
 public:
  // Renders `task` (a MuJoCo task of config.task); agent_seed and sample_seed come from the run's RNG.
  PixelRun(const ExperimentConfig& config, std::unique_ptr<Task> task, uint64_t agent_seed, uint64_t sample_seed);

  PixelTask& env() { return env_; }
  rl::DrqV2Agent& agent() { return agent_; }
  const rl::FrameReplay& replay() const { return replay_; }

  // A training episode: reset the task and open a replay episode with its first frame.
  void begin_episode(uint64_t seed);
  // One training agent step with `action`: stored with its true reward (method sac), the episode closed at
  // its end.
  PixelStep step(const Eigen::VectorXf& action);
  // The update of agent step `step` when it is due (step >= seed_steps, step % update_every == 0, a complete
  // episode stored); returns whether one ran and fills `stats`.
  bool update(int64_t step, rl::DrqV2UpdateStats& stats);

  // agent.ckpt, replay.ckpt and pixel.ckpt (the rendered task's state and stack, the sampling RNG) under
  // `prefix` (a folder path ending in '/'). load() throws std::runtime_error naming the file on a mismatch.
  void save(const std::string& prefix) const;
  void load(const std::string& prefix);

 private:
  int64_t seed_steps_;
  PixelTask env_;
  rl::DrqV2Agent agent_;
  rl::FrameReplay replay_;
  Rng sample_rng_;
  rl::FrameBatch batch_;
  bool started_ = false;  // the task has been reset (it has a state to save)
};

}  // namespace surf
