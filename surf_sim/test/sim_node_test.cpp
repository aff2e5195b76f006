// The simulator node's services: task description, seeded resets, lock-step steps, refusals that change nothing.
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <surf_msgs/EnvInfo.h>
#include <surf_msgs/EnvReset.h>
#include <surf_msgs/EnvStep.h>
#include <surf_msgs/rostest_main.h>

#include <cmath>
#include <limits>

namespace {

class SimNode : public testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(ros::service::waitForService("/sim/step", ros::Duration(60.0)));
    info_ = nh_.serviceClient<surf_msgs::EnvInfo>("/sim/info");
    reset_ = nh_.serviceClient<surf_msgs::EnvReset>("/sim/reset");
    step_ = nh_.serviceClient<surf_msgs::EnvStep>("/sim/step", /*persistent=*/true);
  }
  surf_msgs::EnvStep::Response step(const std::vector<double>& action) {
    surf_msgs::EnvStep srv;
    srv.request.action = action;
    EXPECT_TRUE(step_.call(srv));
    return srv.response;
  }
  ros::NodeHandle nh_;
  ros::ServiceClient info_, reset_, step_;
};

TEST_F(SimNode, DescribesWalkerWalk) {
  surf_msgs::EnvInfo srv;
  ASSERT_TRUE(info_.call(srv));
  EXPECT_EQ(srv.response.task, "walker-walk");
  EXPECT_EQ(srv.response.obs_dim, 24u);
  EXPECT_EQ(srv.response.action_dim, 6u);
  EXPECT_EQ(srv.response.actuator_names.size(), 6u);
  EXPECT_EQ(srv.response.episode_length, 1000u);
  EXPECT_NEAR(srv.response.control_timestep, 0.025, 1e-12);
  unsigned total = 0;
  for (auto s : srv.response.obs_block_sizes) total += s;
  EXPECT_EQ(total, 24u);
}

TEST_F(SimNode, SeededResetIsReproducibleAndStepsReachTheTimeLimit) {
  surf_msgs::EnvReset a, b, c;
  a.request.seed = b.request.seed = 7;
  c.request.seed = 8;
  ASSERT_TRUE(reset_.call(c));
  ASSERT_TRUE(reset_.call(a));
  ASSERT_TRUE(a.response.ok) << a.response.error;
  const auto first = step({0.1, -0.2, 0.3, 0.0, 0.5, -1.0});
  ASSERT_TRUE(reset_.call(b));
  EXPECT_EQ(a.response.observation, b.response.observation);
  EXPECT_NE(a.response.observation, c.response.observation);
  EXPECT_EQ(step({0.1, -0.2, 0.3, 0.0, 0.5, -1.0}).observation, first.observation);  // lock-step replay

  int steps = 1;
  surf_msgs::EnvStep::Response last;
  while (steps < 1000) {
    last = step({0.0, 0.0, 0.0, 0.0, 0.0, 0.0});
    ASSERT_TRUE(last.ok) << last.error;
    ++steps;
    ASSERT_EQ(last.episode_step, static_cast<unsigned>(steps));
    ASSERT_GE(last.reward, 0.0);
    ASSERT_LE(last.reward, 1.0);
    if (steps < 1000) {
      ASSERT_FALSE(last.time_limit);
    }
  }
  EXPECT_TRUE(last.time_limit);
  EXPECT_EQ(last.state.task, "walker-walk");
  EXPECT_EQ(last.state.qpos.size(), 9u);
  const auto after_end = step({0.0, 0.0, 0.0, 0.0, 0.0, 0.0});
  EXPECT_FALSE(after_end.ok);  // no stepping past the time limit without a reset
  EXPECT_FALSE(after_end.error.empty());
}

TEST_F(SimNode, RefusesBadActionsWithoutChangingState) {
  surf_msgs::EnvReset r;
  r.request.seed = 3;
  ASSERT_TRUE(reset_.call(r));
  const auto wrong_size = step({0.0, 0.0});
  EXPECT_FALSE(wrong_size.ok);
  EXPECT_NE(wrong_size.error.find("6"), std::string::npos) << wrong_size.error;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(step({nan, 0, 0, 0, 0, 0}).ok);
  EXPECT_FALSE(step({0, 0, 0, 0, 0, INFINITY}).ok);
  const auto good = step({0, 0, 0, 0, 0, 0});
  ASSERT_TRUE(good.ok);
  EXPECT_EQ(good.episode_step, 1u);  // the refused calls did not advance the episode
}

TEST_F(SimNode, PublishesSimulatedClock) {
  rosgraph_msgs::Clock last;
  int received = 0;
  auto sub = nh_.subscribe<rosgraph_msgs::Clock>("/clock", 100, [&](const rosgraph_msgs::Clock::ConstPtr& c) {
    last = *c;
    ++received;
  });
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(20.0);
  while (sub.getNumPublishers() == 0 && ros::WallTime::now() < deadline) ros::WallDuration(0.05).sleep();
  surf_msgs::EnvReset r;
  r.request.seed = 1;
  ASSERT_TRUE(reset_.call(r));
  for (int i = 0; i < 20; ++i) step({0, 0, 0, 0, 0, 0});
  while (received < 20 && ros::WallTime::now() < deadline) ros::WallDuration(0.01).sleep();
  EXPECT_GE(received, 20);
  EXPECT_GT(last.clock.toSec(), 0.0);
}

}  // namespace

int main(int argc, char** argv) { return surf_msgs::rostest_main(argc, argv, "sim_node_test", 1); }
