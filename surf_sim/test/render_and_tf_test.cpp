// The simulator node's ~render service (images of given states, refusals, the stepped simulation untouched)
// and its tf2 body frames (stamped with the /clock time, at tf_rate of simulated time).
#include <geometry_msgs/TransformStamped.h>
#include <gtest/gtest.h>
#include <ros/master.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <surf_msgs/EnvReset.h>
#include <surf_msgs/EnvStep.h>
#include <surf_msgs/RenderSegment.h>
#include <surf_msgs/rostest_main.h>
#include <tf2_msgs/TFMessage.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <limits>
#include <mutex>
#include <set>
#include <string>
#include <vector>

namespace {

using surf_msgs::SimState;

std::vector<double> action_at(int k) {
  std::vector<double> a(6);
  for (int i = 0; i < 6; ++i) a[i] = std::sin(0.3 * k + 1.7 * i);
  return a;
}

// Mean absolute difference of two equally sized images, per byte.
double mean_abs_difference(const sensor_msgs::Image& a, const sensor_msgs::Image& b) {
  double sum = 0.0;
  for (size_t i = 0; i < a.data.size(); ++i) sum += std::abs(int(a.data[i]) - int(b.data[i]));
  return sum / static_cast<double>(a.data.size());
}

size_t distinct_colours(const sensor_msgs::Image& image) {
  std::set<uint32_t> colours;
  for (size_t i = 0; i + 2 < image.data.size(); i += 3)
    colours.insert(image.data[i] << 16 | image.data[i + 1] << 8 | image.data[i + 2]);
  return colours.size();
}

class SimRenderTf : public testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(ros::service::waitForService("/sim/render", ros::Duration(60.0)));
    reset_ = nh_.serviceClient<surf_msgs::EnvReset>("/sim/reset");
    step_ = nh_.serviceClient<surf_msgs::EnvStep>("/sim/step", /*persistent=*/true);
    render_ = nh_.serviceClient<surf_msgs::RenderSegment>("/sim/render", /*persistent=*/true);
    ASSERT_TRUE(nh_.getParam("/sim/render_width", default_width_));
    ASSERT_TRUE(nh_.getParam("/sim/render_height", default_height_));
    ASSERT_TRUE(nh_.getParam("/sim/render_max_size", max_size_));
  }
  surf_msgs::EnvReset::Response reset(uint64_t seed) {
    surf_msgs::EnvReset srv;
    srv.request.seed = seed;
    EXPECT_TRUE(reset_.call(srv));
    EXPECT_TRUE(srv.response.ok) << srv.response.error;
    return srv.response;
  }
  surf_msgs::EnvStep::Response step(const std::vector<double>& action) {
    surf_msgs::EnvStep srv;
    srv.request.action = action;
    EXPECT_TRUE(step_.call(srv));
    EXPECT_TRUE(srv.response.ok) << srv.response.error;
    return srv.response;
  }
  // The states of the first `n` steps of a seeded episode.
  std::vector<SimState> episode_states(uint64_t seed, int n) {
    reset(seed);
    std::vector<SimState> states;
    for (int k = 0; k < n; ++k) states.push_back(step(action_at(k)).state);
    return states;
  }
  surf_msgs::RenderSegment::Response render(const std::vector<SimState>& states, uint32_t width = 0,
                                            uint32_t height = 0, const std::string& camera = "") {
    surf_msgs::RenderSegment srv;
    srv.request.states = states;
    srv.request.width = width;
    srv.request.height = height;
    srv.request.camera = camera;
    EXPECT_TRUE(render_.call(srv));
    return srv.response;
  }
  void expect_refused(const surf_msgs::RenderSegment::Response& r, const std::string& mentions) {
    EXPECT_FALSE(r.ok);
    EXPECT_TRUE(r.frames.empty());
    EXPECT_NE(r.error.find(mentions), std::string::npos)
        << "error '" << r.error << "' should mention " << mentions;
  }

  ros::NodeHandle nh_;
  ros::ServiceClient reset_, step_, render_;
  int default_width_ = 0, default_height_ = 0, max_size_ = 0;
};

TEST_F(SimRenderTf, RendersOneImagePerStateAtTheDefaultSize) {
  const auto states = episode_states(31, 60);
  const auto r = render({states[0], states[59], states[0]});
  ASSERT_TRUE(r.ok) << r.error;
  ASSERT_EQ(r.frames.size(), 3u);
  for (const auto& f : r.frames) {
    EXPECT_EQ(static_cast<int>(f.width), default_width_);
    EXPECT_EQ(static_cast<int>(f.height), default_height_);
    EXPECT_EQ(f.encoding, "rgb8");
    EXPECT_EQ(f.step, f.width * 3);
    ASSERT_EQ(f.data.size(), static_cast<size_t>(f.step) * f.height);
    EXPECT_GT(distinct_colours(f), 30u) << "a blank or flat image";
  }
  EXPECT_GT(mean_abs_difference(r.frames[0], r.frames[1]), 0.5) << "1.5 s of motion did not show";
  EXPECT_EQ(r.frames[0].data, r.frames[2].data) << "one state, two different images";
}

TEST_F(SimRenderTf, HonoursSizeAndCameraOfTheRequest) {
  const auto states = episode_states(32, 3);
  const auto small = render(states, 96, 64, "side");
  ASSERT_TRUE(small.ok) << small.error;
  ASSERT_EQ(small.frames.size(), 3u);
  EXPECT_EQ(small.frames[0].width, 96u);
  EXPECT_EQ(small.frames[0].height, 64u);
  EXPECT_EQ(small.frames[0].data.size(), 96u * 64u * 3u);
  const auto only_width = render({states[0]}, 128, 0);
  ASSERT_TRUE(only_width.ok) << only_width.error;
  EXPECT_EQ(only_width.frames[0].width, 128u);
  EXPECT_EQ(static_cast<int>(only_width.frames[0].height), default_height_);
  EXPECT_TRUE(render({}).ok);  // nothing to draw is not an error: zero frames
}

TEST_F(SimRenderTf, RenderingDoesNotDisturbTheSimulation) {
  const auto other = episode_states(33, 10);
  // Reference: an episode stepped without rendering.
  reset(34);
  std::vector<surf_msgs::EnvStep::Response> plain;
  for (int k = 0; k < 10; ++k) plain.push_back(step(action_at(k)));
  // The same episode with renders of other states (and a refused render) in the middle.
  reset(34);
  for (int k = 0; k < 10; ++k) {
    const auto s = step(action_at(k));
    EXPECT_EQ(s.observation, plain[k].observation) << "step " << k;
    EXPECT_EQ(s.reward, plain[k].reward) << "step " << k;
    EXPECT_EQ(s.state.qpos, plain[k].state.qpos) << "step " << k;
    EXPECT_EQ(s.state.qvel, plain[k].state.qvel) << "step " << k;
    EXPECT_EQ(s.state.qacc_warmstart, plain[k].state.qacc_warmstart) << "step " << k;
    EXPECT_EQ(s.state.sensordata, plain[k].state.sensordata) << "step " << k;
    EXPECT_EQ(s.episode_step, plain[k].episode_step);
    if (k == 4) {
      ASSERT_TRUE(render(other).ok);
      ASSERT_TRUE(render({other[9]}, 64, 64).ok);
      SimState bad = other[0];
      bad.qpos.pop_back();
      ASSERT_FALSE(render({bad}).ok);
    }
  }
}

TEST_F(SimRenderTf, RefusesBadRequestsWithAReason) {
  const auto states = episode_states(35, 2);
  SimState other_task = states[0];
  other_task.task = "cheetah-run";
  expect_refused(render({states[0], other_task}), "cheetah-run");
  SimState short_qpos = states[1];
  short_qpos.qpos.resize(3);
  expect_refused(render({short_qpos}), "qpos");
  SimState nan_qvel = states[1];
  nan_qvel.qvel[2] = std::numeric_limits<double>::quiet_NaN();
  const auto nan = render({states[0], nan_qvel});
  expect_refused(nan, "qvel");
  EXPECT_NE(nan.error.find("states[1]"), std::string::npos) << nan.error;
  expect_refused(render(states, 0, 0, "no_such_camera"), "side");  // the message lists the model's cameras
  expect_refused(render(states, static_cast<uint32_t>(max_size_) + 1, 64), std::to_string(max_size_));
  expect_refused(render(states, 64, 100000), std::to_string(max_size_));
  int max_states = 0;
  ASSERT_TRUE(nh_.getParam("/sim/render_max_states", max_states));
  expect_refused(render(std::vector<SimState>(max_states + 1, states[0]), 8, 8), std::to_string(max_states));
  const auto good = render(states);  // refusals leave the service working
  ASSERT_TRUE(good.ok) << good.error;
  EXPECT_EQ(good.frames.size(), 2u);
}

// Not a pass/fail figure (the machine is shared): prints the service's frame rate for a query segment.
TEST_F(SimRenderTf, MeasureFrameRateOfASixtyStateSegment) {
  const auto states = episode_states(36, 60);
  ASSERT_TRUE(render({states[0]}).ok);  // the default renderer exists already; this warms the connection
  const auto start = std::chrono::steady_clock::now();
  const auto r = render(states);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_TRUE(r.ok) << r.error;
  ASSERT_EQ(r.frames.size(), 60u);
  std::cout << "[ fps      ] ~render, 60 walker-walk states at " << default_width_ << "x" << default_height_
            << ": " << seconds << " s per call = " << 60.0 / seconds << " frames/s (incl. transport)"
            << std::endl;
}

TEST_F(SimRenderTf, PublishesBodyFramesStampedWithTheSimulatedTime) {
  std::string parent, prefix;
  double rate = 0.0;
  ASSERT_TRUE(nh_.getParam("/sim/tf_parent_frame", parent));
  ASSERT_TRUE(nh_.getParam("/sim/tf_child_prefix", prefix));
  ASSERT_TRUE(nh_.getParam("/sim/tf_rate", rate));
  ASSERT_GT(rate, 0.0);
  const std::string torso = prefix + "torso";

  std::mutex mutex;
  std::vector<ros::Time> clocks, torso_stamps;
  auto clock_sub =
      nh_.subscribe<rosgraph_msgs::Clock>("/clock", 1000, [&](const rosgraph_msgs::Clock::ConstPtr& c) {
        std::lock_guard<std::mutex> lock(mutex);
        clocks.push_back(c->clock);
      });
  auto tf_sub = nh_.subscribe<tf2_msgs::TFMessage>("/tf", 1000, [&](const tf2_msgs::TFMessage::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex);
    for (const auto& t : m->transforms)
      if (t.child_frame_id == torso && t.header.frame_id == parent) torso_stamps.push_back(t.header.stamp);
  });
  tf2_ros::Buffer buffer;
  tf2_ros::TransformListener listener(buffer);
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(20.0);
  while ((clock_sub.getNumPublishers() == 0 || tf_sub.getNumPublishers() == 0) &&
         ros::WallTime::now() < deadline)
    ros::WallDuration(0.05).sleep();
  ros::WallDuration(0.3).sleep();  // let the listener's own subscription connect too
  // A message published before a subscriber's link has finished its handshake is lost (ROS 1 topics): step until
  // one /clock arrives, so that every step counted below is received (on a loaded machine the first ones were not).
  reset(36);
  for (int k = 0; ros::WallTime::now() < deadline; ++k) {
    step(action_at(k));
    ros::WallDuration(0.05).sleep();
    std::lock_guard<std::mutex> lock(mutex);
    if (!clocks.empty() && !torso_stamps.empty()) break;
  }
  {
    std::lock_guard<std::mutex> lock(mutex);
    ASSERT_FALSE(clocks.empty()) << "no /clock message arrived";
    clocks.clear();
    torso_stamps.clear();
  }

  reset(37);
  const int steps = 20;
  std::vector<double> heights;  // the walker's observation "height" (index 14) is the torso's world z
  for (int k = 0; k < steps; ++k) heights.push_back(step(action_at(k)).observation.at(14));
  while (ros::WallTime::now() < deadline) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (clocks.size() >= static_cast<size_t>(steps) && !torso_stamps.empty() &&
          torso_stamps.back() >= clocks[steps - 1] - ros::Duration(1.0 / rate + 1e-6))
        break;
    }
    ros::WallDuration(0.02).sleep();
  }
  std::lock_guard<std::mutex> lock(mutex);
  ASSERT_EQ(clocks.size(), static_cast<size_t>(steps));  // one /clock message per step
  // Every frame sent during the episode carries the /clock time of a step; about tf_rate per simulated
  // second.
  size_t in_episode = 0;
  for (const auto& stamp : torso_stamps) {
    if (stamp < clocks.front()) continue;
    ++in_episode;
    EXPECT_NE(std::find(clocks.begin(), clocks.end(), stamp), clocks.end()) << stamp << " is no /clock time";
  }
  const double expected = (clocks.back() - clocks.front()).toSec() * rate + 1.0;
  EXPECT_NEAR(static_cast<double>(in_episode), expected, 1.0);

  const geometry_msgs::TransformStamped t =
      buffer.lookupTransform(parent, torso, ros::Time(0), ros::Duration(5.0));
  const auto step_index = std::find(clocks.begin(), clocks.end(), t.header.stamp) - clocks.begin();
  ASSERT_LT(step_index, steps) << "latest torso frame at " << t.header.stamp
                               << " is not a step's /clock time";
  EXPECT_GE(t.header.stamp, clocks.back() - ros::Duration(1.0 / rate + 1e-6));
  EXPECT_DOUBLE_EQ(t.transform.translation.z, heights[step_index]);
  const auto& q = t.transform.rotation;
  EXPECT_NEAR(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z, 1.0, 1e-9);
  for (const char* body : {"right_thigh", "right_leg", "right_foot", "left_thigh", "left_leg", "left_foot"})
    EXPECT_TRUE(buffer.canTransform(parent, prefix + body, ros::Time(0))) << body;
}

// The cheetah node of the launch file: tf_rate 0 advertises no /tf; its renderer is its own task's.
TEST_F(SimRenderTf, SecondNodeWithoutFramesRendersOnlyItsTask) {
  ASSERT_TRUE(ros::service::waitForService("/sim_cheetah/render", ros::Duration(60.0)));
  XmlRpc::XmlRpcValue request, response, payload;
  request[0] = ros::this_node::getName();
  ASSERT_TRUE(ros::master::execute("getSystemState", request, response, payload, true));
  std::set<std::string> tf_publishers;
  for (int i = 0; i < payload[0].size(); ++i)  // publishers: [topic, [node, ...]]
    if (std::string(payload[0][i][0]) == "/tf")
      for (int j = 0; j < payload[0][i][1].size(); ++j)
        tf_publishers.insert(std::string(payload[0][i][1][j]));
  EXPECT_EQ(tf_publishers.count("/sim"), 1u);
  EXPECT_EQ(tf_publishers.count("/sim_cheetah"), 0u) << "tf_rate 0 must not advertise /tf";

  auto cheetah_reset = nh_.serviceClient<surf_msgs::EnvReset>("/sim_cheetah/reset");
  auto cheetah_render = nh_.serviceClient<surf_msgs::RenderSegment>("/sim_cheetah/render");
  surf_msgs::EnvReset r;
  r.request.seed = 38;
  ASSERT_TRUE(cheetah_reset.call(r));
  ASSERT_TRUE(r.response.ok) << r.response.error;
  surf_msgs::RenderSegment srv;
  srv.request.states = {r.response.state};
  ASSERT_TRUE(cheetah_render.call(srv));
  ASSERT_TRUE(srv.response.ok) << srv.response.error;
  EXPECT_EQ(srv.response.frames.size(), 1u);
  EXPECT_GT(distinct_colours(srv.response.frames.at(0)), 30u);
  srv.request.states = {episode_states(39, 1)[0]};  // a walker state from the other node
  ASSERT_TRUE(cheetah_render.call(srv));
  expect_refused(srv.response, "walker-walk");
}

}  // namespace

int main(int argc, char** argv) { return surf_msgs::rostest_main(argc, argv, "sim_render_tf_test", 2); }
