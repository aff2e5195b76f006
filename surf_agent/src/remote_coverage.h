// PPE's EXT through the ROS graph (docs/ppe.md "Through the ROS graph"): the agent's copy of reward_node's Morse
// network. CoverageModel messages wait in their own queue until the agent installs a reward model; then the
// network of that version and reward model is installed with it (surf::CoverageInbox checks and pairs them), so
// EXT acts with the network of the same round as in process. Malformed messages are refused with a warning.
#pragma once

#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <surf_msgs/CoverageModel.h>

#include <cstdint>
#include <string>
#include <vector>

#include "surf/loop/coverage_snapshot.h"
#include "surf/loop/experiment_config.h"

namespace surf_agent {

class RemoteCoverage {
 public:
  RemoteCoverage(ros::NodeHandle& nh, const std::string& topic, const surf::ExperimentConfig& config, int obs_dim,
                 int action_dim);

  // Waits until the network of reward model `version` (of bytes `reward_model`) is installed; `timeout` [s]
  // (0: forever). Throws std::runtime_error on timeout or shutdown.
  void install(uint32_t version, const std::vector<uint8_t>& reward_model, double timeout);
  // The same without waiting (asynchronous models): true when it is installed.
  bool try_install(uint32_t version, const std::vector<uint8_t>& reward_model);

  const surf::reward::MorseNetwork& current() const { return inbox_.current(); }
  uint32_t installed_version() const { return inbox_.installed_version(); }
  int refused() const { return refused_; }

  // Resuming: the installed network and its pairing (path = the agent's checkpoint's coverage.ckpt).
  void save(const std::string& path) const { inbox_.save(path); }
  void load(const std::string& path) { inbox_.load(path); }

 private:
  bool try_install(uint32_t version, uint64_t reward_checksum);
  void refuse(const std::string& why);

  std::string topic_;
  surf::CoverageInbox inbox_;
  int refused_ = 0;
  ros::CallbackQueue queue_;  // drained only while installing: the main thread owns the inbox
  ros::Subscriber sub_;       // last: unsubscribed first
};

}  // namespace surf_agent
