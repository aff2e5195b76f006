// What the scripted teacher needs of a QueryRound before it labels it. The round arrives on a subscribed topic,
// so anything may be in it; a malformed one used to end the node (an exception from the callback, or an
// allocation of a claimed shape), and, the topic being latched, end it again after every respawn.
#pragma once

#include <surf_msgs/QueryRound.h>

#include <cstddef>
#include <string>

namespace surf_teacher {

constexpr size_t kMaxSegmentSteps = 100000;  // far beyond any configured segment (50-60 steps)
constexpr size_t kMaxRoundQueries = 100000;  // the paper's largest round asks 100
constexpr size_t kMaxRecentReturns = 100;    // reward_node sends the last 10

// Why the scripted teacher cannot label `round` ("" = it can): no queries, segments of different or absurd
// lengths, true rewards missing, of the wrong count or not finite, a label window outside the segment, no or
// non-finite recent returns, or no episode length.
std::string scripted_round_error(const surf_msgs::QueryRound& round);

}  // namespace surf_teacher
