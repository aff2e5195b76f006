// experiment.launch at smoke scale: status with progress, evaluations and feedback rounds on their topics, and
// a results folder (config, CSVs, checkpoint, bag) consistent with what was published.
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <std_msgs/String.h>
#include <surf_msgs/EvaluationResult.h>
#include <surf_msgs/ExperimentStatus.h>
#include <surf_msgs/FeedbackRoundResult.h>
#include <surf_msgs/rostest_main.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <vector>

namespace {

TEST(ExperimentDriver, SmokeRunEndsByItselfAndLeavesItsResults) {
  ros::NodeHandle nh, p("~");
  std::string folder;
  ASSERT_TRUE(p.getParam("run_folder", folder));
  std::mutex mutex;
  std::vector<uint64_t> eval_steps;
  std::vector<uint32_t> rounds;
  surf_msgs::ExperimentStatus last;
  int statuses = 0;
  std::string config;
  auto s1 = nh.subscribe<surf_msgs::EvaluationResult>("/surf/evaluation", 100, [&](const auto& m) {
    std::lock_guard<std::mutex> l(mutex);
    eval_steps.push_back(m->step);
  });
  auto s2 = nh.subscribe<surf_msgs::FeedbackRoundResult>("/surf/feedback_round", 100, [&](const auto& m) {
    std::lock_guard<std::mutex> l(mutex);
    rounds.push_back(m->feedback_round);
  });
  auto s3 = nh.subscribe<surf_msgs::ExperimentStatus>("/surf/status", 100, [&](const auto& m) {
    std::lock_guard<std::mutex> l(mutex);
    last = *m;
    ++statuses;
  });
  auto s4 = nh.subscribe<std_msgs::String>("/surf/config", 1, [&](const auto& m) {
    std::lock_guard<std::mutex> l(mutex);
    config = m->data;
  });

  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(240.0);
  while (ros::WallTime::now() < deadline) {
    {
      std::lock_guard<std::mutex> l(mutex);
      if (last.finished) break;
    }
    ros::WallDuration(0.1).sleep();
  }
  {
    std::lock_guard<std::mutex> l(mutex);
    ASSERT_TRUE(last.finished) << "the driver did not finish in time";
    EXPECT_EQ(last.step, 3000u);
    EXPECT_EQ(last.total_steps, 3000u);
    EXPECT_EQ(last.method, "surf");
    EXPECT_EQ(last.total_feedback, 20u);
    EXPECT_EQ(last.labelled_feedback, 20u);
    EXPECT_GE(statuses, 2);
    EXPECT_EQ(eval_steps, (std::vector<uint64_t>{1000, 2000, 3000}));
    EXPECT_EQ(rounds, (std::vector<uint32_t>{0, 1}));
    EXPECT_NE(config.find("method: surf"), std::string::npos);
    EXPECT_NE(config.find("commit: test"), std::string::npos);
  }

  namespace fs = std::filesystem;
  for (const char* f : {"config.yaml", "eval.csv", "train.csv", "feedback.csv", "checkpoint/agent.ckpt",
                        "checkpoint/reward.ckpt", "checkpoint/labelled_pairs.ckpt"})
    EXPECT_TRUE(fs::exists(folder + "/" + f)) << f;
  std::ifstream eval(folder + "/eval.csv");
  int lines = 0;
  for (std::string line; std::getline(eval, line);) ++lines;
  EXPECT_EQ(lines, 1 + 3);

  // The bag is complete once the driver has closed it (it exits right after the final status).
  std::map<std::string, int> counts;
  while (ros::WallTime::now() < deadline) {
    try {
      rosbag::Bag bag(folder + "/run.bag", rosbag::bagmode::Read);
      rosbag::View view(bag);
      counts.clear();
      for (const auto& m : view) ++counts[m.getTopic()];
      if (counts["/surf/evaluation"] == 3) break;
    } catch (const rosbag::BagException&) {
    }
    ros::WallDuration(0.2).sleep();
  }
  EXPECT_EQ(counts["/surf/evaluation"], 3);
  EXPECT_EQ(counts["/surf/feedback_round"], 2);
  EXPECT_EQ(counts["/surf/config"], 1);
  EXPECT_GE(counts["/surf/status"], 2);
}

}  // namespace

int main(int argc, char** argv) { return surf_msgs::rostest_main(argc, argv, "experiment_driver_test", 1); }
