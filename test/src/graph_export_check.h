// graph_surf's dataset check (issue: in-process runs exported as datasets): export_dataset of the graph's run.bag
// and of the in-process run's data log (surf_run --record-data, same configuration and seed) give the same
// episodes (observations, actions, true rewards), the same queries (ids, rounds, segment origins, label windows),
// the same label choices and the same reward-model versions; train_offline (fp32 SURF) from the bag and from
// the in-process export writes the same reward.ckpt.
#pragma once

#include <string>

// gtest expectations; `graph` holds run.bag, `inprocess` data/; the files are written next to them.
void expect_same_exports(const std::string& graph, const std::string& inprocess);
