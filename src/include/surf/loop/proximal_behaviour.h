// The agent side of PPE (docs/ppe.md §6 hook 4): EXT replaces the actor's sample in data collection once the
// Morse network is trained. It holds its own copy of the network (the learner's may be training in another
// thread or process) and its own random stream (SAC's sampling stream is not drawn while EXT acts).
#pragma once

#include <memory>
#include <string>

#include <Eigen/Core>

#include "surf/common/rng.h"
#include "surf/loop/experiment_config.h"
#include "surf/reward/morse_network.h"
#include "surf/rl/proximal_exploration.h"
#include "surf/rl/sac.h"

namespace surf {

class ProximalBehaviour {
 public:
  explicit ProximalBehaviour(const ExperimentConfig& config);

  // Takes a copy of the learner's network when it is trained (until then the actor samples as usual).
  void refresh(const reward::MorseNetwork& learner_net);
  bool active() const { return net_ != nullptr; }
  // a = tanh(mu_E + sigma_T xi) for one observation (requires active()).
  Eigen::VectorXf act(rl::Sac& agent, const Eigen::VectorXf& obs);
  // The last act()'s means and std (for the KL check of tests and diagnostics).
  const rl::BehaviourActions& last() const { return last_; }
  const rl::ProximalExplorationConfig& ext() const { return ext_; }

  // The stream's state (the network is the learner's, restored with it, and refreshed after a load).
  void save(const std::string& path) const;
  void load(const std::string& path);

 private:
  rl::ProximalExplorationConfig ext_;
  float log_std_min_, log_std_max_;
  Rng rng_;
  std::unique_ptr<reward::MorseNetwork> net_;
  rl::BehaviourActions last_;
};

}  // namespace surf
