// A real MuJoCo task that is made to diverge at chosen (episode, step) points: before that step it sets a
// velocity beyond MuJoCo's bad-number threshold, so the task's own divergence path (mjWARN_BAD, diverged,
// done) ends the episode early, as a physics blow-up in a long run would.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <utility>

#include "surf/tasks/task.h"

namespace surf {

class DivergingTask : public Task {
 public:
  // `diverge_at`: 0-based training episode -> 0-based episode step whose step() diverges.
  DivergingTask(std::unique_ptr<Task> inner, std::map<int, int> diverge_at)
      : inner_(std::move(inner)), diverge_at_(std::move(diverge_at)) {}

  const TaskSpec& spec() const override { return inner_->spec(); }
  Eigen::VectorXd reset(uint64_t seed) override {
    ++episode_;
    return inner_->reset(seed);
  }
  StepResult step(const Eigen::Ref<const Eigen::VectorXd>& action) override {
    const auto it = diverge_at_.find(episode_);
    if (it != diverge_at_.end() && inner_->episode_step() == it->second) {
      SimState blown = inner_->save_state();
      blown.qvel[0] = 1e12;  // finite, so restore_state() accepts it
      inner_->restore_state(blown);
      ++forced_;
    }
    return inner_->step(action);
  }
  Eigen::VectorXd observation() const override { return inner_->observation(); }
  SimState save_state() const override { return inner_->save_state(); }
  void restore_state(const SimState& state) override { inner_->restore_state(state); }
  int episode_step() const override { return inner_->episode_step(); }
  bool episode_over() const override { return inner_->episode_over(); }
  std::vector<BodyPose> body_poses() const override { return inner_->body_poses(); }

  int forced_divergences() const { return forced_; }

 private:
  std::unique_ptr<Task> inner_;
  std::map<int, int> diverge_at_;
  int episode_ = -1;
  int forced_ = 0;
};

}  // namespace surf
