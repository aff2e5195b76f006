// 300 seeded malformed QueryRounds published to a live scripted teacher, then a well-formed round 0: the teacher
// is still running (it is a required node of the launch) and answers every query of the real round.
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <surf_msgs/QueryRound.h>
#include <surf_msgs/SubmitLabels.h>
#include <surf_msgs/rostest_main.h>

#include <cmath>
#include <limits>
#include <mutex>
#include <random>
#include <set>

namespace {

surf_msgs::QueryRound round_of(uint32_t number, int queries) {
  surf_msgs::QueryRound round;
  round.feedback_round = number;
  round.first_round = number == 0;
  round.episode_length = 1000;
  round.recent_true_returns = {100.0};
  for (int i = 0; i < queries; ++i) {
    surf_msgs::SegmentPairQuery q;
    q.query_id = 1 + uint64_t(i);
    q.label_window_start = 5;
    q.label_window_steps = 50;
    for (auto* s : {&q.first, &q.second}) {
      s->steps = 60;
      s->true_reward.assign(60, 0.1f * float(i + 1));
    }
    round.queries.push_back(q);
  }
  return round;
}

TEST(ScriptedTeacherFuzz, SurvivesMalformedRoundsAndAnswersTheRealOne) {
  ros::NodeHandle nh;
  std::mutex mutex;
  std::set<uint64_t> answered;
  auto server = nh.advertiseService<surf_msgs::SubmitLabels::Request, surf_msgs::SubmitLabels::Response>(
      "/surf/submit_labels", [&](surf_msgs::SubmitLabels::Request& req, surf_msgs::SubmitLabels::Response& res) {
        std::lock_guard<std::mutex> lock(mutex);
        for (const auto& l : req.labels) {
          answered.insert(l.query_id);
          res.accepted_query_ids.push_back(l.query_id);
        }
        return true;
      });
  auto pub = nh.advertise<surf_msgs::QueryRound>("/surf/queries", 1000);
  const ros::WallTime wait_until = ros::WallTime::now() + ros::WallDuration(20.0);
  while (pub.getNumSubscribers() == 0 && ros::WallTime::now() < wait_until) ros::WallDuration(0.05).sleep();
  ASSERT_GT(pub.getNumSubscribers(), 0u) << "the teacher never subscribed";

  std::mt19937_64 rng(29);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int k = 0; k < 300; ++k) {
    surf_msgs::QueryRound round = round_of(k % 3 == 0 ? 0u : uint32_t(1000 + k), 1 + int(rng() % 3));
    auto& q = round.queries.front();
    switch (rng() % 8) {
      case 0: round.queries.clear(); break;
      case 1: round.recent_true_returns.clear(); break;
      case 2: round.recent_true_returns[0] = double(nan); break;
      case 3: q.first.steps = 1u << 30; break;
      case 4: q.second.true_reward[7] = nan; break;
      case 5: q.label_window_steps = 0; break;
      case 6: q.label_window_start = 58; break;
      default: round.episode_length = 0; break;
    }
    pub.publish(round);
    ros::WallDuration(0.005).sleep();
  }
  ros::WallDuration(1.0).sleep();
  {
    std::lock_guard<std::mutex> lock(mutex);
    EXPECT_TRUE(answered.empty()) << "a malformed round was answered";
  }
  pub.publish(round_of(0, 4));  // the real round 0, after malformed rounds numbered 0
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(20.0);
  while (ros::WallTime::now() < deadline) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (answered.size() == 4) break;
    }
    ros::WallDuration(0.05).sleep();
  }
  std::lock_guard<std::mutex> lock(mutex);
  EXPECT_EQ(answered, (std::set<uint64_t>{1, 2, 3, 4}));
}

}  // namespace

int main(int argc, char** argv) { return surf_msgs::rostest_main(argc, argv, "scripted_teacher_fuzz_test", 2); }
