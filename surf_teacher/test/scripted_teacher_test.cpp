// A fake reward learner publishes one round and serves SubmitLabels, failing the first call: the teacher must
// answer every query once, with the oracle's choice over the label window, and resend after the failure.
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <surf_msgs/QueryRound.h>
#include <surf_msgs/SubmitLabels.h>
#include <surf_msgs/rostest_main.h>

#include <map>
#include <mutex>

namespace {

surf_msgs::Segment segment(float window_reward, float outside_reward) {
  surf_msgs::Segment s;
  s.steps = 60;
  s.obs_dim = 1;
  s.action_dim = 1;
  s.obs.assign(60, 0.f);
  s.action.assign(60, 0.f);
  s.true_reward.assign(60, outside_reward);
  for (int t = 5; t < 55; ++t) s.true_reward[t] = window_reward;
  return s;
}

TEST(ScriptedTeacher, AnswersEveryQueryAndResendsUntilAcknowledged) {
  ros::NodeHandle nh;
  std::mutex mutex;
  std::map<uint64_t, surf_msgs::PreferenceLabel> stored;
  int calls = 0;
  auto server = nh.advertiseService<surf_msgs::SubmitLabels::Request, surf_msgs::SubmitLabels::Response>(
      "/surf/submit_labels", [&](surf_msgs::SubmitLabels::Request& req, surf_msgs::SubmitLabels::Response& res) {
        std::lock_guard<std::mutex> lock(mutex);
        if (calls++ == 0) return false;  // the first delivery fails: the teacher must resend
        for (const auto& l : req.labels) {
          if (l.query_id == 99) {
            res.refused_query_ids.push_back(l.query_id);
            res.refused_reasons.push_back("unknown query id");
            continue;
          }
          stored[l.query_id] = l;
          res.accepted_query_ids.push_back(l.query_id);
        }
        return true;
      });
  auto pub = nh.advertise<surf_msgs::QueryRound>("/surf/queries", 1, /*latch=*/true);

  surf_msgs::QueryRound round;
  round.feedback_round = 0;
  round.first_round = true;
  round.episode_length = 1000;
  round.recent_true_returns = {0.0};
  // (window reward of first, of second, outside reward): the oracle only looks at steps 5..54.
  const float pairs[4][3] = {{0.2f, 0.5f, 0.f}, {0.9f, 0.1f, 0.f}, {0.3f, 0.3f, 0.f}, {0.4f, 0.6f, 5.f}};
  for (int i = 0; i < 4; ++i) {
    surf_msgs::SegmentPairQuery q;
    q.query_id = 10 + i;
    q.task = "walker-walk";
    q.first = segment(pairs[i][0], pairs[i][2]);
    q.second = segment(pairs[i][1], 0.f);
    q.label_window_start = 5;
    q.label_window_steps = 50;
    round.queries.push_back(q);
  }
  round.queries.push_back(round.queries.front());
  round.queries.back().query_id = 99;  // the learner refuses this one: a refusal is final
  pub.publish(round);

  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(30.0);
  while (ros::WallTime::now() < deadline) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (stored.size() == 4) break;
    }
    ros::WallDuration(0.05).sleep();
  }
  ros::WallDuration(1.0).sleep();  // any duplicate or further resend would arrive now
  std::lock_guard<std::mutex> lock(mutex);
  ASSERT_EQ(stored.size(), 4u);
  EXPECT_GE(calls, 2);
  EXPECT_LE(calls, 3);  // no resending after everything was acknowledged or refused
  using L = surf_msgs::PreferenceLabel;
  EXPECT_EQ(stored[10].choice, L::SECOND);
  EXPECT_EQ(stored[11].choice, L::FIRST);
  EXPECT_EQ(stored[12].choice, L::FIRST);   // tie -> first (y = 0), as B-Pref
  EXPECT_EQ(stored[13].choice, L::SECOND);  // the large reward outside the window is ignored
  for (const auto& [id, l] : stored) {
    EXPECT_EQ(l.teacher_kind, L::TEACHER_SCRIPTED);
    EXPECT_EQ(l.teacher_id, "oracle");
    EXPECT_EQ(l.feedback_round, 0u);
  }
}

}  // namespace

int main(int argc, char** argv) { return surf_msgs::rostest_main(argc, argv, "scripted_teacher_test", 2); }
