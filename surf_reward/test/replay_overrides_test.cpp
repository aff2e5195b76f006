// reward_node's ~config_overrides rules (replay.launch set:=...): live runs refuse any, replays refuse task and
// teacher keys and malformed entries, and accept the rest (their values are validated by surf::with_overrides).
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "replay_overrides.h"

namespace {

using surf_reward::check_config_overrides;

std::string message_of(const std::vector<std::string>& overrides, bool replay) {
  try {
    check_config_overrides(overrides, replay);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(ReplayOverrides, NoOverridesAreFineLiveAndInReplay) {
  EXPECT_NO_THROW(check_config_overrides({}, false));
  EXPECT_NO_THROW(check_config_overrides({}, true));
}

TEST(ReplayOverrides, LiveRunsRefuseEveryOverride) {
  const auto msg = message_of({"reward.lr=0.001"}, false);
  EXPECT_NE(msg.find("for replays only"), std::string::npos) << msg;
}

TEST(ReplayOverrides, ReplaysAcceptRewardAndMethodSettings) {
  EXPECT_NO_THROW(check_config_overrides({"reward.lr=0.001", "method=pebble", "surf.threshold=0.95", "seed=7"}, true));
}

TEST(ReplayOverrides, ReplaysRefuseTheTask) {
  const auto msg = message_of({"reward.lr=0.001", "task=cheetah-run"}, true);
  EXPECT_NE(msg.find("'task'"), std::string::npos) << msg;
}

TEST(ReplayOverrides, ReplaysRefuseEveryTeacherKey) {
  for (const std::string key : {"feedback.teacher", "feedback.teacher_threshold_quirk"}) {
    const auto msg = message_of({key + "=1"}, true);
    EXPECT_NE(msg.find("'" + key + "'"), std::string::npos) << key << ": " << msg;
    EXPECT_NE(msg.find("recorded /surf/config"), std::string::npos) << msg;
  }
}

TEST(ReplayOverrides, OtherFeedbackKeysAreAccepted) {
  EXPECT_NO_THROW(check_config_overrides({"feedback.per_round=5", "feedback.sampler=entropy"}, true));
}

TEST(ReplayOverrides, MalformedEntriesAreRefusedByName) {
  for (const std::string entry : {"reward.lr", "=3", ""}) {
    const auto msg = message_of({entry}, true);
    EXPECT_NE(msg.find("'" + entry + "' is not dotted.key=value"), std::string::npos) << msg;
  }
}

}  // namespace
