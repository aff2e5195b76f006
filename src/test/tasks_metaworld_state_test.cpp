// save_state()/restore_state() of the Meta-world tasks are exact: mid-episode, with the gripper in contact
// with the object (driven there by the scripted controller), replaying the same actions reproduces
// observations (including the previous-frame slot), rewards and success bit for bit, in the same task
// object and in a fresh one whose model holds another episode's placement.
#include <vector>

#include "tasks/metaworld_scripted.h"
#include "tasks_test_util.h"

namespace surf {
namespace test {
namespace {

struct Rollout {
  std::vector<Eigen::VectorXd> observations;
  std::vector<double> rewards;
  std::vector<bool> successes;
  int contact_changes = 0;
};

Rollout replay(MetaworldTask& task, const std::vector<Eigen::VectorXd>& actions) {
  Rollout out;
  int contacts = task.data()->ncon;
  for (const auto& a : actions) {
    const StepResult r = task.step(a);
    EXPECT_FALSE(r.diverged) << r.divergence;
    out.observations.push_back(r.observation);
    out.rewards.push_back(r.reward);
    out.successes.push_back(r.success);
    out.contact_changes += task.data()->ncon != contacts;
    contacts = task.data()->ncon;
  }
  return out;
}

void expect_identical(const Rollout& a, const Rollout& b, const std::string& what) {
  ASSERT_EQ(a.rewards.size(), b.rewards.size());
  for (size_t t = 0; t < a.rewards.size(); ++t) {
    ASSERT_TRUE(a.observations[t] == b.observations[t]) << what << ": observation differs at step " << t;
    ASSERT_EQ(a.rewards[t], b.rewards[t]) << what << ": reward differs at step " << t;
    ASSERT_EQ(a.successes[t], b.successes[t]) << what << ": success differs at step " << t;
  }
}

class MetaworldState : public ::testing::TestWithParam<std::string> {};

TEST_P(MetaworldState, MidEpisodeInContactIsBitExact) {
  const std::string name = GetParam();
  const auto task = make_metaworld_task(name);
  const auto script = make_metaworld_script(name);
  task->reset(7);
  script->reset();
  // Scripted until the gripper has touched something for a while.
  int steps = 0, in_contact = 0;
  while (in_contact < 10) {
    ASSERT_LT(steps, 300) << name << ": the script made no contact";
    task->step(script->act(*task));
    in_contact += task->data()->ncon > 0 ? 1 : 0;
    ++steps;
  }
  const SimState saved = task->save_state();
  const Eigen::VectorXd obs_at_save = task->observation();
  // The actions to replay: the script's, with noise, recorded on the first run.
  Rng rng(5);
  std::vector<Eigen::VectorXd> actions;
  Rollout original;
  {
    int contacts = task->data()->ncon;
    for (int t = 0; t < 80; ++t) {
      Eigen::VectorXd a = script->act(*task);
      for (int i = 0; i < 4; ++i) a[i] += rng.uniform(-0.5, 0.5);
      actions.push_back(a);
      const StepResult r = task->step(a);
      original.observations.push_back(r.observation);
      original.rewards.push_back(r.reward);
      original.successes.push_back(r.success);
      original.contact_changes += task->data()->ncon != contacts;
      contacts = task->data()->ncon;
    }
  }
  EXPECT_GT(original.contact_changes, 0) << name << ": the replayed stretch should make and break contacts";

  task->restore_state(saved);
  EXPECT_TRUE(task->observation() == obs_at_save) << name;
  expect_identical(original, replay(*task, actions), name + " (same task)");

  const auto fresh = make_metaworld_task(name);
  fresh->reset(12345);
  fresh->step(Eigen::VectorXd::Constant(4, 0.5));
  fresh->restore_state(saved);
  EXPECT_TRUE(fresh->observation() == obs_at_save) << name;
  expect_identical(original, replay(*fresh, actions), name + " (fresh task)");
  EXPECT_EQ(physics_warnings(fresh->data()), 0) << name;
  const SimState again = fresh->save_state();
  EXPECT_EQ(again.mocap_pos.size(), 3u);
  fresh->restore_state(saved);
  EXPECT_EQ(fresh->save_state().mocap_pos, saved.mocap_pos);
  EXPECT_EQ(fresh->save_state().userdata, saved.userdata);
}

INSTANTIATE_TEST_SUITE_P(Tasks, MetaworldState,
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
