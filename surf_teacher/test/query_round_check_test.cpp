// Seeded malformed QueryRounds for the scripted teacher (its subscribed topic): each is refused with a reason
// before anything is allocated from its claimed shape; the well-formed round it was made from is accepted.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "query_round_check.h"

namespace surf_teacher {
namespace {

surf_msgs::QueryRound valid_round(std::mt19937_64& rng, int queries, int steps) {
  std::uniform_real_distribution<float> reward(0.0f, 1.0f);
  surf_msgs::QueryRound round;
  round.feedback_round = 2;
  round.recent_true_returns = {310.0, 295.5};
  round.episode_length = 1000;
  for (int i = 0; i < queries; ++i) {
    surf_msgs::SegmentPairQuery q;
    q.query_id = uint64_t(100 + i);
    q.label_window_start = 5;
    q.label_window_steps = uint32_t(steps - 10);
    for (auto* s : {&q.first, &q.second}) {
      s->steps = uint32_t(steps);
      for (int t = 0; t < steps; ++t) s->true_reward.push_back(reward(rng));
    }
    round.queries.push_back(q);
  }
  return round;
}

TEST(QueryRoundCheck, MalformedRoundsAreRefusedWithAReason) {
  std::mt19937_64 rng(23);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  int refused = 0;
  for (int k = 0; k < 3000; ++k) {
    surf_msgs::QueryRound round = valid_round(rng, 1 + int(rng() % 4), 20 + int(rng() % 50));
    ASSERT_EQ(scripted_round_error(round), "") << k;
    auto& q = round.queries[rng() % round.queries.size()];
    auto& s = rng() % 2 ? q.first : q.second;
    switch (rng() % 11) {
      case 0: round.queries.clear(); break;
      case 1: round.recent_true_returns.clear(); break;
      case 2: round.recent_true_returns.assign(kMaxRecentReturns + 1 + rng() % 1000, 1.0); break;
      case 3: round.recent_true_returns[0] = rng() % 2 ? double(nan) : INFINITY; break;
      case 4: round.episode_length = 0; break;
      case 5: s.steps = rng() % 2 ? 0u : uint32_t(1u << 30); break;  // a huge claimed length over small arrays
      case 6: s.true_reward.resize(rng() % 2 ? 0 : s.true_reward.size() + 1); break;
      case 7: s.true_reward[rng() % s.true_reward.size()] = rng() % 2 ? nan : -INFINITY; break;
      case 8: q.label_window_steps = rng() % 2 ? 0u : uint32_t(s.steps + 1); break;
      case 9: q.label_window_start = uint32_t(s.steps); break;
      default: round.queries.front().first.steps += 1; break;  // the round's length differs from a segment's
    }
    const std::string why = scripted_round_error(round);
    EXPECT_FALSE(why.empty()) << "round " << k << " accepted";
    refused += why.empty() ? 0 : 1;
  }
  EXPECT_EQ(refused, 3000);
}

}  // namespace
}  // namespace surf_teacher
