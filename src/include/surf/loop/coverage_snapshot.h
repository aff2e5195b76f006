// PPE's Morse network on its way from a learner in another process (the ROS graph's reward node) to the agent's
// EXT (docs/ppe.md "Through the ROS graph"): the network's bytes with what the receiver checks before EXT may use
// them, and the agent side's inbox, which pairs each network with the reward model of the same round. ROS-free:
// surf_reward converts the CoverageModel message to and from CoverageSnapshot.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>

#include "surf/reward/morse_network.h"

namespace surf {

constexpr const char* kCoverageFormat = "surf_core/morse_network";

struct CoverageSnapshot {
  uint32_t model_version = 0;   // the reward model trained in the same round (1, 2, ...)
  uint32_t feedback_round = 0;  // model_version - 1
  uint64_t step = 0;
  std::string task;
  uint32_t obs_dim = 0, action_dim = 0;
  int64_t iterations = 0;              // the network's Adam steps (0: untrained)
  uint64_t reward_model_checksum = 0;  // FNV-1a 64 of that reward model's bytes
  std::string format;                  // kCoverageFormat
  uint64_t checksum = 0;               // FNV-1a 64 of payload
  std::string payload;                 // MorseNetwork::write
};

// `net` as the snapshot that goes with reward model `model_version` (>= 1) of `reward_model_bytes`.
CoverageSnapshot make_coverage_snapshot(const reward::MorseNetwork& net, uint32_t model_version, uint64_t step,
                                        const std::string& task, const std::string& reward_model_bytes);
uint64_t reward_model_checksum(const std::string& reward_model_bytes);

// The snapshot's network, read into a copy of `like` (its configuration). Throws std::invalid_argument naming
// the defect: another format, task or dimensions, a version outside [1, max_version] or a round that is not
// version - 1, a payload whose checksum does not match (damaged), that does not parse (truncated, another
// architecture, trailing bytes) or whose iteration count is not the one stated.
std::unique_ptr<reward::MorseNetwork> read_coverage_snapshot(const CoverageSnapshot& snapshot,
                                                             const reward::MorseNetwork& like,
                                                             const std::string& task, uint32_t max_version);

// The agent's side: snapshots as they arrive, installed when the reward model of their round is.
class CoverageInbox {
 public:
  // An untrained network of `config` until the first install; `max_version` = the run's feedback rounds.
  CoverageInbox(const reward::MorseConfig& config, std::string task, uint32_t max_version);

  // Checks a received snapshot and keeps it until its reward model is installed. "" when kept, or skipped as
  // not newer than the installed one (a restarted learner publishes its latest again); otherwise why it is
  // refused (nothing kept).
  std::string receive(const CoverageSnapshot& snapshot);
  // Makes the kept network of reward model `version`, whose bytes have `reward_checksum`, the current one: true
  // when done or already current. Kept networks of that version that belong to another reward model are
  // dropped, the reason in *why ("" when none was; the caller reports it and waits for the right one).
  bool install(uint32_t version, uint64_t reward_checksum, std::string* why);

  const reward::MorseNetwork& current() const { return *current_; }
  uint32_t installed_version() const { return installed_version_; }
  size_t kept() const { return kept_.size(); }

  // The current network and its pairing (resuming: the agent's checkpoint). load() leaves the inbox as it was
  // on error and drops what was kept.
  void save(const std::string& path) const;
  void load(const std::string& path);

  static constexpr size_t kMaxKept = 64;  // snapshots waiting for their reward model (the graph sends one a round)

 private:
  struct Kept {
    uint64_t reward_checksum;
    std::unique_ptr<reward::MorseNetwork> net;
  };
  std::string task_;
  uint32_t max_version_;
  std::unique_ptr<reward::MorseNetwork> current_;
  uint32_t installed_version_ = 0;
  uint64_t installed_checksum_ = 0;
  std::multimap<uint32_t, Kept> kept_;
};

}  // namespace surf
