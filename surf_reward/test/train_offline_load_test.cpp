// The folder train_offline writes is what reward_model_server's ~load expects: the node loads it and predicts
// exactly what the trainer's own model predicts.
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <surf_msgs/LoadRewardModel.h>
#include <surf_msgs/PredictReward.h>
#include <surf_msgs/rostest_main.h>

#include <filesystem>

#include "bag_dataset.h"
#include "offline_trainer.h"
#include "train_offline_fixture.h"

namespace surf_reward::test {
namespace {

TEST(TrainOfflineLoad, RewardModelServerLoadsTheOutputFolder) {
  ros::NodeHandle nh;
  ASSERT_TRUE(ros::service::waitForService("/reward_model/load", ros::Duration(60.0)));
  FixtureOptions o;
  o.episodes = 1;
  o.queries = 40;
  const std::string dir = scratch_folder("load");
  write_bag(dir + "/run.bag", make_fixture(o));
  const BagDataset data = BagDataset::read({dir + "/run.bag"}, {false, 2.0});
  OfflineTrainerOptions options;
  options.method = OfflineMethod::kSupervised;
  options.folds = 2;
  options.verbose = false;
  OfflineTrainer trainer(
      data, training_config(data.config(), options.method, {"reward.surf_update=20"}, "fp32", {}), options);
  const OfflineReport report = trainer.run();
  trainer.write(dir + "/out", report, {dir + "/run.bag"});

  auto load = nh.serviceClient<surf_msgs::LoadRewardModel>("/reward_model/load");
  surf_msgs::LoadRewardModel l;
  l.request.run_folder = dir + "/out";
  ASSERT_TRUE(load.call(l));
  ASSERT_TRUE(l.response.ok) << l.response.error;
  EXPECT_EQ(l.response.task, "walker-walk");
  EXPECT_EQ(l.response.obs_dim, 24u);
  EXPECT_EQ(l.response.action_dim, 6u);

  // Ten recorded steps (first segments of the first pairs) through the node and through the trainer's model.
  const auto& features = data.pairs().first;
  surf_msgs::PredictReward p;
  p.request.rows = 10;
  for (int r = 0; r < 10; ++r) {
    for (int k = 0; k < 24; ++k) p.request.obs.push_back(features(r * 7, k));
    for (int k = 24; k < 30; ++k) p.request.action.push_back(features(r * 7, k));
  }
  auto predict = nh.serviceClient<surf_msgs::PredictReward>("/reward_model/predict");
  ASSERT_TRUE(predict.call(p));
  ASSERT_TRUE(p.response.ok) << p.response.error;
  ASSERT_EQ(p.response.reward.size(), 10u);
  std::vector<float> local(10);
  trainer.model().predict(p.request.obs.data(), p.request.action.data(), 10, local.data());
  for (int r = 0; r < 10; ++r) EXPECT_EQ(p.response.reward[r], local[r]) << r;
  std::filesystem::remove_all(std::filesystem::path(dir).parent_path());
}

}  // namespace
}  // namespace surf_reward::test

int main(int argc, char** argv) { return surf_msgs::rostest_main(argc, argv, "train_offline_load_test"); }
