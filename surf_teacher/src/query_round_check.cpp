#include "query_round_check.h"

#include <cmath>
#include <sstream>

namespace surf_teacher {
namespace {

template <typename... Parts>
std::string text(const Parts&... parts) {
  std::ostringstream out;
  (out << ... << parts);
  return out.str();
}

}  // namespace

std::string scripted_round_error(const surf_msgs::QueryRound& round) {
  if (round.queries.empty()) return "the round has no queries";
  if (round.queries.size() > kMaxRoundQueries)
    return text(round.queries.size(), " queries in one round (at most ", kMaxRoundQueries, ")");
  if (round.recent_true_returns.empty() || round.recent_true_returns.size() > kMaxRecentReturns)
    return text(round.recent_true_returns.size(), " recent true returns (the thresholds need 1 to ",
                kMaxRecentReturns, ")");
  for (double r : round.recent_true_returns)
    if (!std::isfinite(r)) return "a recent true return is NaN or infinite";
  if (round.episode_length == 0) return "episode_length is 0";
  const auto& q0 = round.queries.front();
  const size_t steps = q0.first.steps;
  if (steps == 0 || steps > kMaxSegmentSteps)
    return text("query ", q0.query_id, ": segments of ", steps, " steps (1 to ", kMaxSegmentSteps, ")");
  for (const auto& q : round.queries) {
    if (q.label_window_steps == 0 || size_t(q.label_window_start) + q.label_window_steps > steps)
      return text("query ", q.query_id, ": label window [", q.label_window_start, ", +", q.label_window_steps,
                  ") does not fit a segment of ", steps, " steps");
    if (q.label_window_start != q0.label_window_start || q.label_window_steps != q0.label_window_steps)
      return text("query ", q.query_id, ": another label window than the round's first query");
    for (const auto* s : {&q.first, &q.second}) {
      if (s->steps != steps || s->true_reward.size() != steps)
        return text("query ", q.query_id, ": a segment of ", s->steps, " steps with ", s->true_reward.size(),
                    " true rewards, expected ", steps, " and ", steps);
      for (float r : s->true_reward)
        if (!std::isfinite(r)) return text("query ", q.query_id, ": a true reward is NaN or infinite");
    }
  }
  return "";
}

}  // namespace surf_teacher
