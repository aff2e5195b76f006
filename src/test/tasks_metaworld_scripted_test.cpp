// Each Meta-world task is solvable by its scripted controller and not by chance: quick versions of the
// 50-episode rates that `scripts/bench tasks` measures (records scripted_success/<task>, random_success/<task>).
#include "tasks/metaworld_scripted.h"
#include "tasks_test_util.h"

namespace surf {
namespace test {
namespace {

class MetaworldScripted : public ::testing::TestWithParam<std::string> {};

TEST_P(MetaworldScripted, ScriptSolvesRandomisedEpisodes) {
  const SuccessRate r = measure_success(GetParam(), MetaworldPolicy::kScripted, 5, 1000);
  EXPECT_GE(r.successes, 4) << GetParam() << ": " << r.successes << " of " << r.episodes;
}

TEST_P(MetaworldScripted, RandomActionsDoNot) {
  const SuccessRate r = measure_success(GetParam(), MetaworldPolicy::kRandom, 3, 2000);
  EXPECT_EQ(r.successes, 0) << GetParam();
}

INSTANTIATE_TEST_SUITE_P(Tasks, MetaworldScripted,
                         ::testing::Values("mw-window-open", "mw-door-open", "mw-button-press", "mw-drawer-open",
                                           "mw-sweep-into", "mw-hammer"),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           std::string id = info.param;
                           for (char& c : id)
                             if (c == '-') c = '_';
                           return id;
                         });

}  // namespace
}  // namespace test
}  // namespace surf
