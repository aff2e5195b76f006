// roscpp -> rospy -> roscpp: queries go out, labels come back with every field intact.
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <surf_msgs/PreferenceLabel.h>
#include <surf_msgs/SegmentPairQuery.h>
#include <surf_msgs/rostest_main.h>

#include <map>

namespace {

surf_msgs::Segment make_segment(uint32_t steps, float reward_per_step) {
  surf_msgs::Segment s;
  s.steps = steps;
  s.obs_dim = 3;
  s.action_dim = 2;
  s.obs.assign(steps * 3, 0.5f);
  s.action.assign(steps * 2, -0.25f);
  s.true_reward.assign(steps, reward_per_step);
  s.states.resize(steps);
  for (auto& st : s.states) st.qpos = {0.1, 0.2};
  return s;
}

TEST(RoundTrip, RospyAnswersEveryQuery) {
  ros::NodeHandle nh;
  std::map<uint64_t, surf_msgs::PreferenceLabel> labels;
  auto sub = nh.subscribe<surf_msgs::PreferenceLabel>(
      "labels", 100, [&](const surf_msgs::PreferenceLabel::ConstPtr& l) { labels[l->query_id] = *l; });
  auto pub = nh.advertise<surf_msgs::SegmentPairQuery>("queries", 100);

  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(30.0);
  while ((pub.getNumSubscribers() == 0 || sub.getNumPublishers() == 0) && ros::WallTime::now() < deadline) {
    ros::spinOnce();
    ros::WallDuration(0.05).sleep();
  }
  ASSERT_GT(pub.getNumSubscribers(), 0u) << "rospy node never subscribed";

  // Query k: the first segment earns k/10 per step, the second 0.25 per step -> SECOND iff k < 3 (ties -> FIRST).
  for (uint64_t k = 0; k < 5; ++k) {
    surf_msgs::SegmentPairQuery q;
    q.header.stamp = ros::Time::now();
    q.query_id = 1000 + k;
    q.feedback_round = 7;
    q.task = "walker-walk";
    q.first = make_segment(60, 0.1f * k);
    q.second = make_segment(60, 0.25f);
    q.label_window_start = 5;
    q.label_window_steps = 50;
    pub.publish(q);
  }
  while (labels.size() < 5 && ros::WallTime::now() < deadline) {
    ros::spinOnce();
    ros::WallDuration(0.01).sleep();
  }
  ASSERT_EQ(labels.size(), 5u);
  for (uint64_t k = 0; k < 5; ++k) {
    const auto& l = labels.at(1000 + k);
    EXPECT_EQ(l.feedback_round, 7u);
    EXPECT_EQ(l.choice, k < 3 ? surf_msgs::PreferenceLabel::SECOND : surf_msgs::PreferenceLabel::FIRST) << k;
    EXPECT_EQ(l.teacher_kind, surf_msgs::PreferenceLabel::TEACHER_EXTERNAL);
    EXPECT_EQ(l.teacher_id, "rospy:walker-walk:60");
    EXPECT_LE(l.shown_stamp.toSec(), l.answered_stamp.toSec());
  }
}

}  // namespace

int main(int argc, char** argv) { return surf_msgs::rostest_main(argc, argv, "round_trip_test"); }
