// RewardLearnerBridge after a restart: the journal replayed record by record (transitions, round requests, labels,
// all checked as when they first arrived) and the simulator states brought back from their per-episode files.
#include "reward_learner_bridge.h"

#include <stdexcept>
#include <string>
#include <vector>

#include "surf/common/check.h"

namespace surf_reward {

void RewardLearnerBridge::replay(const std::string& path, const std::string& run_config) {
  std::string warning;
  const auto records = LearnerJournal::read(path, &warning);
  if (!warning.empty()) ROS_WARN("reward_node: %s", warning.c_str());
  if (records.empty()) return;
  if (records.front().kind != JournalRecord::kRun || records.front().run != run_config)
    throw std::runtime_error("the journal " + path + " belongs to another run (other configuration or run folder): "
                             "move it away or choose another run_name");
  ROS_INFO("reward_node: restarting: replaying %zu journal records of %s", records.size() - 1, path.c_str());
  const ros::WallTime start = ros::WallTime::now();
  for (size_t i = 1; i < records.size(); ++i) {
    const auto& r = records[i];
    std::string error;
    if (r.kind == JournalRecord::kTransitions) {
      error = store_transitions(r.transitions, false);
    } else if (r.kind == JournalRecord::kRound) {
      error = request_round(r.round, false);
    } else if (r.kind == JournalRecord::kLabel) {
      error = check_label(r.label);
      if (error.empty()) accept_label(r.label, false);
    }
    if (!error.empty())
      throw std::runtime_error(surf::str("journal ", path, ": record ", i, " does not replay: ", error));
  }
  replayed_ = true;
  ROS_INFO("reward_node: replayed in %.1f s: step %lu, %d rounds done%s, model version %u",
           (ros::WallTime::now() - start).toSec(), static_cast<unsigned long>(session_->next_step()),
           learner_->rounds(), learner_->round_open() ? " and one open" : "", session_->model_version());
}

void RewardLearnerBridge::restore_states_from_log() {
  // Episodes that left the store before the crash may still have files (a crash before their removal).
  state_log_->remove_before(uint64_t(states_evicted_));
  int missing = 0;
  auto fill = [&](uint64_t episode, std::vector<surf_msgs::SimState>& held) {
    std::string warning;
    std::vector<surf_msgs::SimState> logged = state_log_->read(episode, &warning);
    if (!warning.empty()) ROS_WARN("reward_node: %s", warning.c_str());
    for (size_t k = 0; k < held.size(); ++k) {
      if (!held[k].qpos.empty()) continue;  // an older journal carried the state itself
      if (k < logged.size()) {
        held[k] = std::move(logged[k]);
      } else {
        ++missing;
      }
    }
    // States of transitions the journal never acknowledged (a crash between the two writes): the agent
    // sends those transitions again.
    if (logged.size() > held.size() || !warning.empty()) state_log_->truncate(episode, held.size());
  };
  for (size_t k = 0; k < episode_states_.size(); ++k) fill(uint64_t(states_evicted_) + k, episode_states_[k]);
  fill(current_episode_, current_states_);
  if (missing > 0)
    ROS_WARN("reward_node: %d transitions have no simulator state after the restart (their frames cannot be "
             "rendered)", missing);
  if (learner_->round_open())  // the open round was rebuilt during the replay, before the states were back
    for (auto& q : open_round_msg_.queries) attach_states(q);
}

}  // namespace surf_reward
