// sim_node's pixel observations (~reset_pixels, ~step_pixels): the frames, rewards and states an in-process
// surf::PixelTask gives for the same seed and actions, byte for byte; bad settings, actions and frames refused
// with the reason.
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <surf_msgs/EnvResetPixels.h>
#include <surf_msgs/EnvStepPixels.h>
#include <surf_msgs/rostest_main.h>

#include <cmath>
#include <string>
#include <vector>

#include "surf/render/pixel_observation.h"
#include "surf_sim/frame_conversion.h"

namespace {

surf_msgs::PixelSettings settings(uint32_t size, uint32_t repeat, const std::string& camera) {
  surf_msgs::PixelSettings s;
  s.size = size;
  s.action_repeat = repeat;
  s.camera = camera;
  s.fast = true;
  return s;
}

class PixelFrames : public testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(ros::service::waitForService("/sim/step_pixels", ros::Duration(60.0)));
    reset_ = nh_.serviceClient<surf_msgs::EnvResetPixels>("/sim/reset_pixels");
    step_ = nh_.serviceClient<surf_msgs::EnvStepPixels>("/sim/step_pixels");
  }
  surf_msgs::EnvResetPixels::Response reset(uint64_t seed, const surf_msgs::PixelSettings& s) {
    surf_msgs::EnvResetPixels srv;
    srv.request.seed = seed;
    srv.request.pixels = s;
    EXPECT_TRUE(reset_.call(srv));
    return srv.response;
  }
  surf_msgs::EnvStepPixels::Response step(const std::vector<double>& action, const surf_msgs::PixelSettings& s) {
    surf_msgs::EnvStepPixels srv;
    srv.request.action = action;
    srv.request.pixels = s;
    EXPECT_TRUE(step_.call(srv));
    return srv.response;
  }
  ros::NodeHandle nh_;
  ros::ServiceClient reset_, step_;
};

TEST_F(PixelFrames, AreTheInProcessFramesByteForByte) {
  surf::PixelOptions o;
  o.size = 32;
  o.action_repeat = 2;
  surf::PixelTask local("walker-walk", o);
  const auto s = settings(32, 2, local.camera());
  local.reset(11);
  const auto r = reset(11, s);
  ASSERT_TRUE(r.ok) << r.error;
  std::vector<std::uint8_t> frame;
  surf_sim::image_msg_to_chw(r.frame, 32, frame);
  EXPECT_TRUE(frame == local.frame()) << "reset frame";
  Eigen::VectorXd action(6);
  for (int k = 0; k < 40; ++k) {
    for (int i = 0; i < 6; ++i) action[i] = std::sin(0.3 * k + i);
    const surf::PixelStep expected = local.step(action);
    const auto got = step(std::vector<double>(action.data(), action.data() + 6), s);
    ASSERT_TRUE(got.ok) << got.error;
    surf_sim::image_msg_to_chw(got.frame, 32, frame);
    ASSERT_TRUE(frame == local.frame()) << "frame after agent step " << k + 1;
    EXPECT_EQ(got.reward, expected.reward);
    EXPECT_EQ(int(got.control_steps), expected.control_steps);
    EXPECT_EQ(got.episode_step, 2u * (k + 1));
    const Eigen::VectorXd obs = local.state();
    EXPECT_EQ(got.observation, std::vector<double>(obs.data(), obs.data() + obs.size()));
  }
}

TEST_F(PixelFrames, RefusesBadSettingsAndActionsWithTheReason) {
  const auto good = settings(24, 2, "side");
  ASSERT_TRUE(reset(1, good).ok);
  for (const auto& [bad, why] : std::vector<std::pair<surf_msgs::PixelSettings, std::string>>{
           {settings(0, 2, "side"), "frame size"},
           {settings(2000, 2, "side"), "render_max_size"},
           {settings(24, 0, "side"), "action_repeat"},
           {settings(24, 2, ""), "camera"},
           {settings(24, 2, "no-such-camera"), "camera"}}) {
    const auto r = reset(2, bad);
    EXPECT_FALSE(r.ok);
    EXPECT_NE(r.error.find(why), std::string::npos) << r.error;
    const auto st = step(std::vector<double>(6, 0.0), bad);
    EXPECT_FALSE(st.ok);
    EXPECT_TRUE(st.frame.data.empty());
  }
  const auto wrong = step(std::vector<double>(5, 0.0), good);  // 5 of walker's 6 action entries
  EXPECT_FALSE(wrong.ok);
  EXPECT_FALSE(wrong.error.empty());
  const auto fine = step(std::vector<double>(6, 0.0), good);  // the episode is still at step 0 of seed 1
  ASSERT_TRUE(fine.ok) << fine.error;
  EXPECT_EQ(fine.episode_step, 2u);
  EXPECT_EQ(fine.frame.width, 24u);
}

TEST(FrameConversion, RefusesFramesOfAnotherSizeOrEncoding) {
  surf::Image image(8, 8);
  image.at(1, 2, 0) = 200;
  sensor_msgs::Image msg = surf_sim::to_image_msg(image, "side");
  std::vector<std::uint8_t> chw;
  surf_sim::image_msg_to_chw(msg, 8, chw);
  std::vector<std::uint8_t> expected;
  surf::image_to_chw(image, expected);
  EXPECT_EQ(chw, expected);
  EXPECT_EQ(surf_sim::chw_to_image_msg(chw, 8, "side").data, msg.data);
  std::vector<std::uint8_t> untouched = {1, 2, 3};
  EXPECT_THROW(surf_sim::image_msg_to_chw(msg, 84, untouched), std::invalid_argument);
  EXPECT_EQ(untouched.size(), 3u);
  sensor_msgs::Image bgr = msg;
  bgr.encoding = "bgr8";
  EXPECT_THROW(surf_sim::image_msg_to_chw(bgr, 8, chw), std::invalid_argument);
  sensor_msgs::Image cut = msg;
  cut.data.pop_back();
  EXPECT_THROW(surf_sim::image_msg_to_chw(cut, 8, chw), std::invalid_argument);
  EXPECT_THROW(surf_sim::chw_to_image_msg(std::vector<std::uint8_t>(10), 8, "side"), std::invalid_argument);
}

}  // namespace

int main(int argc, char** argv) { return surf_msgs::rostest_main(argc, argv, "pixel_frames_test", 1); }
