// The graph's simulator is the core's simulator: a full episode through sim_node equals an in-process one, bit
// for bit, and a state received from the node restores into a local task and replays identically.
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <surf_msgs/EnvReset.h>
#include <surf_msgs/EnvStep.h>
#include <surf_msgs/rostest_main.h>

#include <random>
#include <vector>

#include "surf/tasks/task.h"
#include "surf_sim/sim_state_conversion.h"

namespace {

TEST(SimMatchesCore, FullEpisodeIsBitIdentical) {
  ros::NodeHandle nh;
  ASSERT_TRUE(ros::service::waitForService("/sim/step", ros::Duration(60.0)));
  auto reset = nh.serviceClient<surf_msgs::EnvReset>("/sim/reset");
  auto step = nh.serviceClient<surf_msgs::EnvStep>("/sim/step", /*persistent=*/true);

  auto local = surf::make_task("cheetah-run");
  surf_msgs::EnvReset r;
  r.request.seed = 42;
  ASSERT_TRUE(reset.call(r));
  ASSERT_TRUE(r.response.ok) << r.response.error;
  const Eigen::VectorXd first = local->reset(42);
  ASSERT_EQ(r.response.observation, std::vector<double>(first.data(), first.data() + first.size()));

  std::mt19937 gen(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  surf_msgs::SimState mid_state;
  std::vector<std::vector<double>> actions;
  std::vector<double> remote_rewards;
  int steps = 0;
  for (bool done = false; !done; ++steps) {
    surf_msgs::EnvStep s;
    s.request.action.resize(6);
    for (double& a : s.request.action) a = u(gen);
    ASSERT_TRUE(step.call(s));
    ASSERT_TRUE(s.response.ok) << s.response.error;
    const surf::StepResult l = local->step(Eigen::Map<const Eigen::VectorXd>(s.request.action.data(), 6));
    ASSERT_EQ(s.response.observation, std::vector<double>(l.observation.data(), l.observation.data() + 17))
        << "step " << steps;
    ASSERT_EQ(s.response.reward, l.reward) << "step " << steps;
    ASSERT_EQ(s.response.time_limit, l.time_limit);
    if (steps == 500) mid_state = s.response.state;
    if (steps > 500) {
      actions.push_back(s.request.action);
      remote_rewards.push_back(s.response.reward);
    }
    done = s.response.time_limit || s.response.diverged;
  }
  EXPECT_EQ(steps, 1000);

  // Restore the node's state of step 500 into a fresh local task and replay the remaining actions.
  auto replay = surf::make_task("cheetah-run");
  replay->reset(0);
  replay->restore_state(surf_sim::from_msg(mid_state));
  for (size_t i = 0; i < actions.size(); ++i)
    ASSERT_EQ(replay->step(Eigen::Map<const Eigen::VectorXd>(actions[i].data(), 6)).reward, remote_rewards[i]) << i;
}

}  // namespace

int main(int argc, char** argv) { return surf_msgs::rostest_main(argc, argv, "sim_matches_core_test"); }
