// save_state()/restore_state() are exact: restoring a mid-episode state (with bodies in contact with the
// ground) and replaying the same actions reproduces observations and rewards bit for bit, in the same task
// object and in a fresh one, for every registered task.
#include <vector>

#include "sim_state_test_util.h"
#include "surf/tasks/task.h"
#include "tasks_test_util.h"

namespace surf {
namespace test {
namespace {

MujocoTask& as_mujoco(Task& task) { return dynamic_cast<MujocoTask&>(task); }

struct Trajectory {
  std::vector<Eigen::VectorXd> observations;
  std::vector<double> rewards;
  std::vector<int> contacts;  // MuJoCo contact count after each step
};

Trajectory replay(Task& task, const std::vector<Eigen::VectorXd>& actions) {
  Trajectory out;
  for (const auto& a : actions) {
    const StepResult r = task.step(a);
    EXPECT_FALSE(r.diverged) << r.divergence;
    out.observations.push_back(r.observation);
    out.rewards.push_back(r.reward);
    out.contacts.push_back(as_mujoco(task).data()->ncon);
  }
  return out;
}

void expect_identical(const Trajectory& a, const Trajectory& b, const std::string& what) {
  ASSERT_EQ(a.rewards.size(), b.rewards.size());
  for (size_t t = 0; t < a.rewards.size(); ++t) {
    ASSERT_TRUE(a.observations[t] == b.observations[t]) << what << ": observation differs at step " << t;
    ASSERT_EQ(a.rewards[t], b.rewards[t]) << what << ": reward differs at step " << t;  // bitwise equal
  }
}

class TaskStateReplay : public ::testing::TestWithParam<std::string> {};

TEST_P(TaskStateReplay, MidEpisodeAcrossContactsIsBitExact) {
  const std::string name = GetParam();
  // Random actions rarely make the Meta-world gripper touch anything; tasks_metaworld_state_test drives them
  // into contact with their scripted controllers instead.
  if (name.rfind("mw-", 0) == 0) GTEST_SKIP() << name << ": covered by tasks_metaworld_state_test";
  const auto task = make_task(name);
  const int nu = task->spec().action_dim;
  Rng rng(99);
  task->reset(7);
  // Walk into the episode until something touches the ground (contacts make the solver's warm start matter).
  int warmup = 0;
  while (warmup < 60 || as_mujoco(*task).data()->ncon == 0) {
    ASSERT_LT(warmup, 500) << name << ": no contact within 500 steps";
    task->step(random_action(rng, nu));
    ++warmup;
  }
  const SimState saved = task->save_state();
  const Eigen::VectorXd obs_at_save = task->observation();
  EXPECT_EQ(saved.episode_step, warmup);

  std::vector<Eigen::VectorXd> actions;
  for (int t = 0; t < 150; ++t) actions.push_back(random_action(rng, nu));
  const Trajectory original = replay(*task, actions);
  int contact_changes = 0;
  for (size_t t = 1; t < original.contacts.size(); ++t)
    contact_changes += original.contacts[t] != original.contacts[t - 1];
  EXPECT_GT(contact_changes, 0) << name << ": the replayed stretch should make and break contacts";

  // Same object, after the original ran on.
  task->restore_state(saved);
  EXPECT_EQ(task->episode_step(), warmup);
  EXPECT_TRUE(task->observation() == obs_at_save) << name;
  expect_identical(original, replay(*task, actions), name + " (same task)");

  // A fresh object that never ran this episode, after a different episode of its own.
  const auto fresh = make_task(name);
  fresh->reset(12345);
  fresh->step(random_action(rng, nu));
  fresh->restore_state(saved);
  EXPECT_TRUE(fresh->observation() == obs_at_save) << name;
  expect_identical(original, replay(*fresh, actions), name + " (fresh task)");
  EXPECT_EQ(physics_warnings(as_mujoco(*fresh).data()), 0);

  // Saving again after a restore gives back the same snapshot.
  fresh->restore_state(saved);
  test::expect_same_sim_state(fresh->save_state(), saved, name + " (saved again after a restore)");
}

TEST_P(TaskStateReplay, EpisodeBookkeepingIsPartOfTheState) {
  const auto task = make_task(GetParam());
  const int nu = task->spec().action_dim;
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(nu);
  task->reset(1);
  SimState near_end = task->save_state();
  near_end.episode_step = task->spec().episode_length - 1;
  task->restore_state(near_end);
  const StepResult last = task->step(zero);
  EXPECT_TRUE(last.time_limit);
  EXPECT_EQ(last.episode_step, task->spec().episode_length);
  const SimState over = task->save_state();
  EXPECT_TRUE(over.episode_over);
  task->restore_state(near_end);  // rewinding re-opens the episode
  EXPECT_FALSE(task->episode_over());
  EXPECT_NO_THROW(task->step(zero));
  task->restore_state(over);
  EXPECT_THROW(task->step(zero), std::logic_error);
}

INSTANTIATE_TEST_SUITE_P(AllTasks, TaskStateReplay, ::testing::ValuesIn(task_names()),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           std::string id = info.param;
                           for (char& c : id)
                             if (c == '-') c = '_';
                           return id;
                         });

}  // namespace
}  // namespace test
}  // namespace surf
