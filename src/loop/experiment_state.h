// Private to the loop module: the parts of Experiment that experiment.cpp and experiment_checkpoint.cpp
// share.
#pragma once

#include <memory>

#include "surf/loop/experiment.h"
#include "surf/rl/state_entropy.h"

namespace surf {

struct Experiment::EntropyState {
  std::unique_ptr<rl::StateEntropyReward> reward;
};

}  // namespace surf
