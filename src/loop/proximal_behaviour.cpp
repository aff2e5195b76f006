#include "surf/loop/proximal_behaviour.h"

#include <sstream>
#include <stdexcept>

#include "surf/common/check.h"
#include "surf/nn/serialize.h"

namespace surf {
namespace {
constexpr uint32_t kBehaviourVersion = 1;
}  // namespace

ProximalBehaviour::ProximalBehaviour(const ExperimentConfig& config)
    : log_std_min_(static_cast<float>(config.sac.log_std_min)),
      log_std_max_(static_cast<float>(config.sac.log_std_max)),
      rng_(config.seed * 1000003ull + 6151ull) {
  require(config.ppe.ext, "ProximalBehaviour: ppe.ext is off");
  ext_.epsilon = config.ppe.epsilon;
  ext_.validate();
}

void ProximalBehaviour::refresh(const reward::MorseNetwork& learner_net) {
  if (learner_net.trained()) net_ = std::make_unique<reward::MorseNetwork>(learner_net);
}

Eigen::VectorXf ProximalBehaviour::act(rl::Sac& agent, const Eigen::VectorXf& obs) {
  require(active(), "EXT: the Morse network is not trained yet");
  const nn::Matrix obs_row = obs.transpose();
  reward::MorseNetwork& net = *net_;
  const rl::ActionGradient gradient = [&net](const nn::Matrix& o, const nn::Matrix& a) {
    nn::Matrix features(o.rows(), o.cols() + a.cols());
    features << o, a;
    return net.action_gradient(features);
  };
  last_ = rl::proximal_actions(agent.actor(), obs_row, log_std_min_, log_std_max_, gradient, ext_, rng_);
  return last_.action.row(0).transpose();
}

void ProximalBehaviour::save(const std::string& path) const {
  nn::BinaryWriter out;
  std::ostringstream state;
  Rng copy = rng_;  // engine() is non-const; streaming a copy writes the same state
  state << copy.engine();
  out.text("rng", state.str());
  out.save(path, "proximal_behaviour", kBehaviourVersion);
}

void ProximalBehaviour::load(const std::string& path) {
  nn::BinaryReader in(path, "proximal_behaviour", kBehaviourVersion);
  std::istringstream state(in.text("rng"));
  std::mt19937_64 engine;
  state >> engine;
  if (state.fail()) throw std::runtime_error(str("EXT checkpoint '", path, "': unreadable RNG state"));
  in.expect_end();
  rng_.engine() = engine;
}

}  // namespace surf
