// PPE's Morse network snapshot (surf_core CoverageSnapshot) <-> surf_msgs/CoverageModel: field for field, the
// header left to the caller. The checks are the core's (read_coverage_snapshot, CoverageInbox).
#pragma once

#include <surf_msgs/CoverageModel.h>

#include "surf/loop/coverage_snapshot.h"

namespace surf_reward {

surf_msgs::CoverageModel to_coverage_msg(const surf::CoverageSnapshot& snapshot);
surf::CoverageSnapshot from_coverage_msg(const surf_msgs::CoverageModel& msg);

}  // namespace surf_reward
