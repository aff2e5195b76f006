// A short in-process SURF run writes its folder; the node loads it and must predict exactly what the run's own
// ensemble predicts, refuse malformed requests, and keep serving the old model when a load fails.
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <surf_msgs/LoadRewardModel.h>
#include <surf_msgs/PredictReward.h>
#include <surf_msgs/rostest_main.h>

#include <cmath>
#include <random>

#include "surf/loop/experiment.h"
#include "surf/loop/run_recorder.h"

namespace {

TEST(RewardModelServer, ServesTheRunsRewardModel) {
  ros::NodeHandle nh, p("~");
  std::string folder;
  ASSERT_TRUE(p.getParam("work_dir", folder));
  ASSERT_TRUE(ros::service::waitForService("/reward_model/predict", ros::Duration(60.0)));
  auto load = nh.serviceClient<surf_msgs::LoadRewardModel>("/reward_model/load");
  auto predict = nh.serviceClient<surf_msgs::PredictReward>("/reward_model/predict");

  surf_msgs::PredictReward before;
  before.request.rows = 0;
  ASSERT_TRUE(predict.call(before));
  EXPECT_FALSE(before.response.ok);
  EXPECT_NE(before.response.error.find("no reward model"), std::string::npos);

  // One feedback round at step 1000, then a checkpoint: the folder a real run leaves.
  const auto config = surf::load_experiment_config(SURF_CONFIG_DEFAULT, "smoke",
                                                    {"method=surf", "precision=fp32", "steps=1100"});
  surf::Experiment run(config);
  surf::RunRecorderOptions options;
  options.folder = folder;
  options.commit = "test";
  options.progress_every_s = 0;
  surf::RunRecorder recorder(run, options);
  run.run(&recorder);
  recorder.checkpoint();

  surf_msgs::LoadRewardModel l;
  l.request.run_folder = folder;
  ASSERT_TRUE(load.call(l));
  ASSERT_TRUE(l.response.ok) << l.response.error;
  EXPECT_EQ(l.response.task, "walker-walk");
  EXPECT_EQ(l.response.obs_dim, 24u);
  EXPECT_EQ(l.response.action_dim, 6u);

  std::mt19937 gen(3);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  surf_msgs::PredictReward q;
  q.request.rows = 7;
  for (int i = 0; i < 7 * 24; ++i) q.request.obs.push_back(u(gen));
  for (int i = 0; i < 7 * 6; ++i) q.request.action.push_back(u(gen));
  ASSERT_TRUE(predict.call(q));
  ASSERT_TRUE(q.response.ok) << q.response.error;
  ASSERT_EQ(q.response.reward.size(), 7u);
  std::vector<float> local(7);
  run.in_process_learner()->ensemble().predict(q.request.obs.data(), q.request.action.data(), 7, local.data());
  for (int i = 0; i < 7; ++i) {
    EXPECT_EQ(q.response.reward[i], local[i]) << i;
    EXPECT_GT(q.response.reward[i], -1.f);
    EXPECT_LT(q.response.reward[i], 1.f);
  }

  auto bad = q;
  bad.request.rows = 8;  // sizes no longer match
  ASSERT_TRUE(predict.call(bad));
  EXPECT_FALSE(bad.response.ok);
  auto nan = q;
  nan.request.obs[5] = NAN;
  ASSERT_TRUE(predict.call(nan));
  EXPECT_FALSE(nan.response.ok);

  surf_msgs::LoadRewardModel missing;
  missing.request.run_folder = folder + "/does-not-exist";
  ASSERT_TRUE(load.call(missing));
  EXPECT_FALSE(missing.response.ok);
  EXPECT_FALSE(missing.response.error.empty());
  surf_msgs::PredictReward again = q;
  ASSERT_TRUE(predict.call(again));
  ASSERT_TRUE(again.response.ok);
  EXPECT_EQ(again.response.reward, q.response.reward);  // the old model is still served
  EXPECT_EQ(again.response.model_version, l.response.model_version);
}

}  // namespace

int main(int argc, char** argv) { return surf_msgs::rostest_main(argc, argv, "reward_model_server_test"); }
