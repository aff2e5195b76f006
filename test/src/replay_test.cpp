// A recorded run replayed into a live reward_node (launch/replay.launch: rosbag play with its clock, reward_node
// in replay mode, the scripted teacher): the replay trains the recorded run's reward model again, byte for byte
// (fp32, same teacher), and a bag with a missing transition or a bag that ends early is reported, not trained
// on silently. Both launches run against this test's master, as a user would type them.
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <surf_msgs/Transition.h>
#include <surf_msgs/rostest_main.h>

#include "surf/loop/experiment_config.h"
#include "surf/tasks/task.h"
#include "surf_sim/sim_state_conversion.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace {

namespace fs = std::filesystem;

std::string param(const std::string& name) {
  std::string value;
  if (!ros::NodeHandle("~").getParam(name, value)) ADD_FAILURE() << "missing test parameter ~" << name;
  return value;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

int run(const std::string& command, const std::string& log) {
  const std::string line = command + " > " + log + " 2>&1";
  return std::system(line.c_str());
}

// A copy of the recorded bag's configuration and transitions, without the transitions `drop` says.
template <typename Drop>
void copy_bag(const std::string& from, const std::string& to, Drop drop) {
  rosbag::Bag in(from, rosbag::bagmode::Read), out(to, rosbag::bagmode::Write);
  for (const auto& m : rosbag::View(in)) {
    if (m.getTopic() != "/surf/config" && m.getTopic() != "/surf/transitions") continue;
    if (auto t = m.instantiate<surf_msgs::Transition>(); t && drop(t->step)) continue;
    out.write(m.getTopic(), m.getTime(), m, m.getConnectionHeader());
  }
}

class Replay : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    folder_ = param("folder");
    fs::create_directories(folder_);
    // The recorded run: SURF smoke, in one process (experiment_driver writes its bag).
    const std::string record = "roslaunch " + param("experiment_launch") +
                               " graph:=false preset:=smoke method:=surf precision:=fp32 seed:=5 commit:=test"
                               " results_dir:=" + folder_ + " run_name:=recorded";
    ASSERT_EQ(run(record, folder_ + "/recorded.log"), 0) << record;
    ASSERT_TRUE(fs::exists(folder_ + "/recorded/run.bag"));
  }
  // Replays `bag` into a fresh output folder and returns its replay.json.
  static std::string replay(const std::string& bag, const std::string& name, const std::string& extra = "") {
    const std::string out = folder_ + "/" + name;
    const std::string command = "roslaunch " + param("replay_launch") + " bag:=" + bag + " out:=" + out + " " + extra;
    run(command, out + ".log");  // roslaunch says 0 however its required node ended: replay.json tells
    return read_file(out + "/replay.json");
  }
  static std::string folder_;
};
std::string Replay::folder_;

TEST_F(Replay, TrainsTheRecordedRunsRewardModelAgain) {
  const std::string json = replay(folder_ + "/recorded/run.bag", "replay");
  EXPECT_NE(json.find("\"outcome\": \"complete\""), std::string::npos) << json;
  EXPECT_NE(json.find("\"steps_replayed\": 3000"), std::string::npos) << json;
  EXPECT_NE(json.find("\"step\": 1000"), std::string::npos) << json;
  EXPECT_NE(json.find("\"step\": 2000"), std::string::npos) << json;
  const std::string replayed = read_file(folder_ + "/replay/checkpoint/reward.ckpt");
  ASSERT_FALSE(replayed.empty());
  EXPECT_TRUE(replayed == read_file(folder_ + "/recorded/checkpoint/reward.ckpt"))
      << "the replayed reward model differs from the recorded run's";
  // The folder serves as an initial model: its config names the run's task.
  EXPECT_NE(read_file(folder_ + "/replay/config.yaml").find("walker-walk"), std::string::npos);
  // A second replay into the same folder is refused (nothing overwritten).
  const std::string again = "roslaunch " + param("replay_launch") + " bag:=" + folder_ + "/recorded/run.bag out:=" +
                            folder_ + "/replay";
  run(again, folder_ + "/replay_again.log");
  EXPECT_NE(read_file(folder_ + "/replay_again.log").find("already holds a replay"), std::string::npos);
  EXPECT_TRUE(read_file(folder_ + "/replay/checkpoint/reward.ckpt") == replayed);
}

// Other reward settings on the same experience: the recorded configuration with overrides (here SURF's
// threshold and learning rate) trains another model; what cannot change in a replay is refused by name.
TEST_F(Replay, OverridesTrainOtherSettingsOnTheSameExperience) {
  const std::string json = replay(folder_ + "/recorded/run.bag", "replay_set", "set:='surf.threshold=0.95 reward.lr=1e-4'");
  EXPECT_NE(json.find("\"outcome\": \"complete\""), std::string::npos) << json;
  const surf::ExperimentConfig recorded = surf::load_resolved_config(folder_ + "/recorded/config.yaml");
  const surf::ExperimentConfig changed = surf::load_resolved_config(folder_ + "/replay_set/config.yaml");
  EXPECT_DOUBLE_EQ(changed.surf.threshold, 0.95);
  EXPECT_DOUBLE_EQ(changed.reward.lr, 1e-4);
  EXPECT_EQ(surf::with_overrides(changed, {"surf.threshold=" + std::to_string(recorded.surf.threshold),
                                           "reward.lr=" + std::to_string(recorded.reward.lr)})
                .to_yaml(),
            recorded.to_yaml())
      << "only the overridden keys changed";
  const std::string model = read_file(folder_ + "/replay_set/checkpoint/reward.ckpt");
  ASSERT_FALSE(model.empty());
  EXPECT_FALSE(model == read_file(folder_ + "/recorded/checkpoint/reward.ckpt")) << "the overrides changed nothing";

  replay(folder_ + "/recorded/run.bag", "replay_task", "set:=task=cheetah-run");
  EXPECT_NE(read_file(folder_ + "/replay_task.log").find("'task' cannot change in a replay"), std::string::npos);
  EXPECT_FALSE(fs::exists(folder_ + "/replay_task/checkpoint/reward.ckpt"));
}

// An in-process run's transitions carry the simulator state each action was taken in, as the graph's do, so a
// human teacher can be shown its segments on replay: restoring a state and applying the action gives the
// recorded next observation again.
TEST_F(Replay, TheInProcessBagCarriesTheSimulatorStates) {
  rosbag::Bag bag(folder_ + "/recorded/run.bag", rosbag::bagmode::Read);
  auto task = surf::make_task("walker-walk");
  int transitions = 0, checked = 0;
  for (const auto& m : rosbag::View(bag, rosbag::TopicQuery("/surf/transitions"))) {
    const auto t = m.instantiate<surf_msgs::Transition>();
    ASSERT_TRUE(t);
    ++transitions;
    ASSERT_EQ(t->state.task, "walker-walk") << "step " << t->step;
    ASSERT_FALSE(t->state.qpos.empty()) << "step " << t->step;
    if (t->step % 250 != 0 && t->step != 2999) continue;
    task->restore_state(surf_sim::from_msg(t->state));
    Eigen::VectorXd action(t->action.size());
    for (size_t i = 0; i < t->action.size(); ++i) action[i] = t->action[i];
    const Eigen::VectorXf next = task->step(action).observation.cast<float>();
    ASSERT_EQ(std::vector<float>(next.data(), next.data() + next.size()), t->next_obs) << "step " << t->step;
    ++checked;
  }
  EXPECT_EQ(transitions, 3000);
  EXPECT_EQ(checked, 13);
}

TEST_F(Replay, AMissingTransitionStopsTheReplayWithItsStep) {
  const std::string bag = folder_ + "/gap.bag";
  copy_bag(folder_ + "/recorded/run.bag", bag, [](uint64_t step) { return step == 1500; });
  const std::string json = replay(bag, "replay_gap");
  EXPECT_NE(json.find("\"outcome\": \"failed\""), std::string::npos) << json;
  EXPECT_NE(json.find("steps 1500..1500 never arrived"), std::string::npos) << json;
  EXPECT_FALSE(fs::exists(folder_ + "/replay_gap/checkpoint/reward.ckpt")) << "a failed replay leaves no model";
}

TEST_F(Replay, ABagThatEndsEarlyKeepsTheRoundsItHad) {
  const std::string bag = folder_ + "/short.bag";
  copy_bag(folder_ + "/recorded/run.bag", bag, [](uint64_t step) { return step >= 1500; });
  const std::string json = replay(bag, "replay_short", "idle_timeout:=3");
  EXPECT_NE(json.find("\"outcome\": \"the bag ended early\""), std::string::npos) << json;
  EXPECT_NE(json.find("\"steps_replayed\": 1500"), std::string::npos) << json;
  EXPECT_NE(json.find("\"step\": 1000"), std::string::npos) << json;
  EXPECT_EQ(json.find("\"step\": 2000"), std::string::npos) << json;
  EXPECT_TRUE(fs::exists(folder_ + "/replay_short/checkpoint/reward.ckpt"));
}

}  // namespace

int main(int argc, char** argv) { return surf_msgs::rostest_main(argc, argv, "replay_test"); }
