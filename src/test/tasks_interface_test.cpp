// The Task contract through make_task(): specs, the action policy (size, NaN/Inf, clipping), stepping before
// reset, the time limit, divergence handling, model-file errors and restore_state() validation.
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <stdexcept>

#include "surf/tasks/task.h"
#include "tasks_test_util.h"

namespace surf {
namespace test {
namespace {

MujocoTask& as_mujoco(Task& task) { return dynamic_cast<MujocoTask&>(task); }

bool same_state(const SimState& a, const SimState& b) {
  return a.time == b.time && a.qpos == b.qpos && a.qvel == b.qvel && a.act == b.act && a.ctrl == b.ctrl &&
         a.qacc_warmstart == b.qacc_warmstart && a.episode_step == b.episode_step;
}

// Expects `call` to throw E with a message containing `fragment`.
template <typename E, typename F>
void expect_throw_with(F call, const std::string& fragment) {
  try {
    call();
    ADD_FAILURE() << "expected an exception mentioning '" << fragment << "'";
  } catch (const E& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST(TaskFactory, KnowsTheDmcTasks) {
  const auto names = task_names();
  for (const char* expected : {"cheetah-run", "walker-run", "walker-stand", "walker-walk"})
    EXPECT_NE(std::find(names.begin(), names.end(), expected), names.end()) << expected;
  EXPECT_TRUE(std::is_sorted(names.begin(), names.end()));
  for (const auto& name : names) EXPECT_EQ(make_task(name)->spec().name, name);
}

TEST(TaskFactory, UnknownNameListsKnownNames) {
  expect_throw_with<std::invalid_argument>([] { make_task("walker-fly"); }, "walker-fly");
  expect_throw_with<std::invalid_argument>([] { make_task("walker-fly"); }, "walker-walk");
}

TEST(TaskSpecs, DmcLayouts) {
  struct Expected {
    const char* name;
    int obs, act, substeps;
    double dt;
    std::vector<std::pair<std::string, int>> blocks;
  };
  const std::vector<Expected> expected = {
      {"walker-stand", 24, 6, 10, 0.0025, {{"orientations", 14}, {"height", 1}, {"velocity", 9}}},
      {"walker-walk", 24, 6, 10, 0.0025, {{"orientations", 14}, {"height", 1}, {"velocity", 9}}},
      {"walker-run", 24, 6, 10, 0.0025, {{"orientations", 14}, {"height", 1}, {"velocity", 9}}},
      {"cheetah-run", 17, 6, 1, 0.01, {{"position", 8}, {"velocity", 9}}}};
  for (const auto& e : expected) {
    const auto task = make_task(e.name);
    const TaskSpec& s = task->spec();
    EXPECT_EQ(s.obs_dim, e.obs) << e.name;
    EXPECT_EQ(s.action_dim, e.act) << e.name;
    EXPECT_EQ(static_cast<int>(s.actuator_names.size()), e.act) << e.name;
    EXPECT_EQ(s.substeps, e.substeps) << e.name;
    EXPECT_DOUBLE_EQ(s.physics_timestep, e.dt) << e.name;
    EXPECT_DOUBLE_EQ(s.control_timestep, e.dt * e.substeps) << e.name;
    EXPECT_EQ(s.episode_length, 1000) << e.name;
    ASSERT_EQ(s.obs_blocks.size(), e.blocks.size()) << e.name;
    int offset = 0;
    for (size_t i = 0; i < e.blocks.size(); ++i) {
      EXPECT_EQ(s.obs_blocks[i].name, e.blocks[i].first) << e.name;
      EXPECT_EQ(s.obs_blocks[i].offset, offset) << e.name;
      EXPECT_EQ(s.obs_blocks[i].size, e.blocks[i].second) << e.name;
      offset += e.blocks[i].second;
    }
    EXPECT_EQ(s.block("velocity").size, 9);
    expect_throw_with<std::invalid_argument>([&] { s.block("nonsense"); }, "velocity");
  }
  EXPECT_EQ(make_task("walker-walk")->spec().actuator_names,
            (std::vector<std::string>{"right_hip", "right_knee", "right_ankle", "left_hip", "left_knee",
                                      "left_ankle"}));
  EXPECT_EQ(make_task("cheetah-run")->spec().actuator_names,
            (std::vector<std::string>{"bthigh", "bshin", "bfoot", "fthigh", "fshin", "ffoot"}));
}

TEST(TaskUse, EverythingBeforeResetIsALogicError) {
  const auto task = make_task("walker-walk");
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(6);
  EXPECT_THROW(task->step(zero), std::logic_error);
  EXPECT_THROW(task->observation(), std::logic_error);
  EXPECT_THROW(task->save_state(), std::logic_error);
  EXPECT_EQ(task->reset(1).size(), 24);
  EXPECT_NO_THROW(task->step(zero));
}

TEST(TaskUse, ResetIsDeterministicInTheSeed) {
  const auto a = make_task("walker-walk");
  const auto b = make_task("walker-walk");
  const Eigen::VectorXd first = a->reset(42);
  EXPECT_EQ(first, b->reset(42));
  EXPECT_NE(first, b->reset(43));
  a->step(Eigen::VectorXd::Constant(6, 0.3));
  EXPECT_EQ(a->reset(42), first);  // a reset forgets the previous episode entirely
  EXPECT_EQ(a->episode_step(), 0);
}

TEST(TaskActions, WrongSizeAndNonFiniteAreRejectedWithoutSideEffects) {
  const auto task = make_task("cheetah-run");
  task->reset(3);
  const SimState before = task->save_state();
  expect_throw_with<std::invalid_argument>([&] { task->step(Eigen::VectorXd::Zero(5)); }, "5 entries");
  Eigen::VectorXd bad = Eigen::VectorXd::Zero(6);
  bad[2] = std::numeric_limits<double>::quiet_NaN();
  expect_throw_with<std::invalid_argument>([&] { task->step(bad); }, "action[2]");
  bad[2] = std::numeric_limits<double>::infinity();
  expect_throw_with<std::invalid_argument>([&] { task->step(bad); }, "action[2]");
  EXPECT_TRUE(same_state(before, task->save_state()));
  EXPECT_EQ(task->episode_step(), 0);
}

TEST(TaskActions, OutOfRangeIsClippedAndTheRangeMapsOntoItself) {
  const auto task = make_task("walker-walk");
  task->reset(5);
  const SimState start = task->save_state();
  Eigen::VectorXd wild(6), clipped(6);
  wild << 7.0, -3.0, 1.5, -1.0000001, 0.25, -0.5;
  clipped << 1.0, -1.0, 1.0, -1.0, 0.25, -0.5;
  double ctrl[6];
  as_mujoco(*task).map_action(wild, ctrl);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(ctrl[i], clipped[i]) << i;  // identity on [-1, 1]
  const StepResult a = task->step(wild);
  task->restore_state(start);
  const StepResult b = task->step(clipped);
  EXPECT_EQ(a.observation, b.observation);
  EXPECT_EQ(a.reward, b.reward);
}

TEST(TaskActions, FloatActionsPassAsACast) {
  const auto task = make_task("walker-walk");
  task->reset(9);
  const SimState start = task->save_state();
  Eigen::VectorXf action_f(6);
  action_f << 0.1f, -0.7f, 0.3f, 0.9f, -0.2f, 0.05f;
  const StepResult from_float = task->step(action_f.cast<double>());  // Ref<const VectorXd> binds the cast
  task->restore_state(start);
  const Eigen::VectorXd action_d = action_f.cast<double>();
  EXPECT_EQ(from_float.observation, task->step(action_d).observation);
}

TEST(TaskEpisodes, TimeLimitAfterExactlyEpisodeLengthSteps) {
  const auto task = make_task("cheetah-run");
  task->reset(11);
  Rng rng(1);
  StepResult r;
  for (int t = 1; t <= 1000; ++t) {
    r = task->step(random_action(rng, 6));
    ASSERT_EQ(r.episode_step, t);
    ASSERT_FALSE(r.diverged) << r.divergence;
    ASSERT_EQ(r.time_limit, t == 1000) << t;
    ASSERT_EQ(r.done(), t == 1000);
    ASSERT_FALSE(r.success);
  }
  EXPECT_TRUE(task->episode_over());
  EXPECT_NEAR(as_mujoco(*task).data()->time, 10.0, 1e-9);  // 1000 control steps of 0.01 s from t = 0
  EXPECT_THROW(task->step(Eigen::VectorXd::Zero(6)), std::logic_error);
  task->reset(12);
  EXPECT_FALSE(task->episode_over());
  EXPECT_NO_THROW(task->step(Eigen::VectorXd::Zero(6)));
  EXPECT_EQ(physics_warnings(as_mujoco(*task).data()), 0);
}

TEST(TaskDivergence, ReportedInTheResultEndsTheEpisodeAndResetRecovers) {
  for (const char* name : {"walker-walk", "cheetah-run"}) {
    const auto task = make_task(name);
    task->reset(2);
    SimState blown = task->save_state();
    blown.qvel[0] = 1e12;  // finite, so restore accepts it, but beyond MuJoCo's bad-number threshold
    task->restore_state(blown);
    const StepResult r = task->step(Eigen::VectorXd::Zero(6));
    EXPECT_TRUE(r.diverged) << name;
    EXPECT_TRUE(r.done()) << name;
    EXPECT_FALSE(r.time_limit) << name;
    EXPECT_NE(r.divergence.find("mjWARN_BAD"), std::string::npos) << r.divergence;
    EXPECT_TRUE(r.observation.allFinite()) << name;
    EXPECT_EQ(r.reward, 0.0) << name;
    EXPECT_TRUE(task->episode_over());
    EXPECT_THROW(task->step(Eigen::VectorXd::Zero(6)), std::logic_error);
    task->reset(3);
    Rng rng(4);
    for (int t = 0; t < 50; ++t) {
      const StepResult ok = task->step(random_action(rng, 6));
      ASSERT_FALSE(ok.diverged) << name << ": " << ok.divergence;
    }
    EXPECT_EQ(physics_warnings(as_mujoco(*task).data()), 0) << name;
  }
}

TEST(TaskState, RestoreRejectsForeignOrBrokenStatesAndKeepsTheCurrentOne) {
  const auto walker = make_task("walker-walk");
  const auto cheetah = make_task("cheetah-run");
  walker->reset(1);
  cheetah->reset(1);
  const SimState current = walker->save_state();
  expect_throw_with<std::invalid_argument>([&] { walker->restore_state(cheetah->save_state()); },
                                           "cheetah-run");
  SimState s = current;
  s.qpos.pop_back();
  expect_throw_with<std::invalid_argument>([&] { walker->restore_state(s); }, "qpos");
  s = current;
  s.qvel[3] = std::numeric_limits<double>::quiet_NaN();
  expect_throw_with<std::invalid_argument>([&] { walker->restore_state(s); }, "qvel[3]");
  s = current;
  s.episode_step = 1001;
  expect_throw_with<std::invalid_argument>([&] { walker->restore_state(s); }, "episode_step");
  EXPECT_TRUE(same_state(current, walker->save_state()));
}

TEST(TaskModelFiles, MissingAndBrokenFilesNameThePathAndTheReason) {
  const std::string dir = testing::TempDir() + "surf_tasks_models";
  std::system(("mkdir -p '" + dir + "'").c_str());
  std::remove((dir + "/walker.xml").c_str());  // left over from an earlier run
  std::remove((dir + "/cheetah.xml").c_str());
  ASSERT_EQ(setenv("SURF_MODEL_DIR", dir.c_str(), 1), 0);
  EXPECT_EQ(model_dir(), dir);
  expect_throw_with<std::runtime_error>([] { make_task("walker-walk"); }, dir + "/walker.xml");
  std::ofstream(dir + "/cheetah.xml") << "<mujoco><worldbody><geom type='sphere'/></worldbody></mujoco>";
  // The sphere has no size: MuJoCo's own complaint must come through.
  expect_throw_with<std::runtime_error>([] { make_task("cheetah-run"); }, "MuJoCo could not load");
  std::ofstream(dir + "/walker.xml")
      << "<mujoco><worldbody><body><geom size='.1'/></body></worldbody></mujoco>";
  expect_throw_with<std::invalid_argument>([] { make_task("walker-walk"); }, "torso");  // loads, wrong model
  ASSERT_EQ(unsetenv("SURF_MODEL_DIR"), 0);
  EXPECT_EQ(model_dir(), SURF_MODEL_DIR_DEFAULT);
  EXPECT_NO_THROW(make_task("walker-walk"));
}


TEST(TaskUse, StartAndFinishStepIsStep) {
  const auto split = make_task("walker-walk"), whole = make_task("walker-walk");
  split->reset(3);
  whole->reset(3);
  const Eigen::VectorXd action = Eigen::VectorXd::Constant(split->spec().action_dim, 0.3);
  for (int i = 0; i < 5; ++i) {
    split->start_step(action);
    const StepResult a = split->finish_step();
    const StepResult b = whole->step(action);
    EXPECT_EQ(a.observation, b.observation);  // bit for bit: the default computes the step in finish_step()
    EXPECT_EQ(a.reward, b.reward);
    EXPECT_EQ(a.episode_step, b.episode_step);
  }
  expect_throw_with<std::logic_error>([&] { split->finish_step(); }, "without start_step");
  split->start_step(action);
  expect_throw_with<std::logic_error>([&] { split->start_step(action); }, "twice");
}

}  // namespace
}  // namespace test
}  // namespace surf
