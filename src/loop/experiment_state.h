// Private to the loop module: the parts of Experiment that experiment.cpp and experiment_checkpoint.cpp
// share.
#pragma once

#include <memory>
#include <string>

#include "surf/loop/experiment.h"
#include "surf/nn/serialize.h"
#include "surf/rl/state_entropy.h"
#include "surf/tasks/task.h"

namespace surf {

struct Experiment::EntropyState {
  std::unique_ptr<rl::StateEntropyReward> reward;
};

// A task's SimState as checkpoint fields (experiment.ckpt, pixel.ckpt); read throws naming `path`.
void write_sim_state(nn::BinaryWriter& out, const SimState& state);
SimState read_sim_state(nn::BinaryReader& in, const std::string& path);

}  // namespace surf
