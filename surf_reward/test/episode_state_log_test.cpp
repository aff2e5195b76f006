// The reward node's per-episode state files: what is appended is read back, a torn last record is dropped and
// reported, truncation keeps the first states exactly, and stale files are removed.
#include "episode_state_log.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace surf_reward {
namespace {

namespace fs = std::filesystem;

surf_msgs::SimState state(double t) {
  surf_msgs::SimState s;
  s.task = "walker-walk";
  s.time = t;
  s.qpos = {t, t + 1, t + 2};
  s.qvel = {-t};
  s.episode_step = static_cast<int32_t>(t);
  return s;
}

class EpisodeStateLogTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = (fs::temp_directory_path() /
            ("surf_state_log_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name())))
               .string();
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string dir_;
};

TEST_F(EpisodeStateLogTest, AppendedStatesAreReadBackInOrder) {
  EpisodeStateLog log(dir_);
  const auto a = state(1), b = state(2), c = state(3);
  log.append(7, {&a, &b});
  log.append(7, {&c});
  log.append(8, {&a});
  std::string warning;
  const auto seven = EpisodeStateLog(dir_).read(7, &warning);
  EXPECT_TRUE(warning.empty());
  ASSERT_EQ(seven.size(), 3u);
  EXPECT_EQ(seven[0], a);
  EXPECT_EQ(seven[1], b);
  EXPECT_EQ(seven[2], c);
  EXPECT_EQ(log.read(8, &warning).size(), 1u);
  EXPECT_TRUE(log.read(9, &warning).empty());  // no file: no states
}

TEST_F(EpisodeStateLogTest, ATornLastRecordIsDroppedAndReported) {
  EpisodeStateLog log(dir_);
  const auto a = state(1), b = state(2);
  log.append(3, {&a, &b});
  const std::string file = dir_ + "/3.states";
  fs::resize_file(file, fs::file_size(file) - 5);
  std::string warning;
  const auto states = log.read(3, &warning);
  ASSERT_EQ(states.size(), 1u);
  EXPECT_EQ(states[0], a);
  EXPECT_NE(warning.find("torn"), std::string::npos) << warning;
  // Truncation also repairs the tail.
  log.truncate(3, 10);
  warning.clear();
  EXPECT_EQ(log.read(3, &warning).size(), 1u);
  EXPECT_TRUE(warning.empty()) << warning;
}

TEST_F(EpisodeStateLogTest, TruncateKeepsTheFirstStates) {
  EpisodeStateLog log(dir_);
  const auto a = state(1), b = state(2), c = state(3);
  log.append(0, {&a, &b, &c});
  log.truncate(0, 2);
  std::string warning;
  const auto states = log.read(0, &warning);
  ASSERT_EQ(states.size(), 2u);
  EXPECT_EQ(states[1], b);
  log.truncate(0, 5);  // longer than the file: unchanged
  EXPECT_EQ(log.read(0, &warning).size(), 2u);
  EXPECT_FALSE(fs::exists(dir_ + "/0.states.tmp"));
}

TEST_F(EpisodeStateLogTest, RemoveBeforeDeletesOnlyOlderEpisodeFiles) {
  EpisodeStateLog log(dir_);
  const auto a = state(1);
  for (uint64_t e : {1, 2, 10, 11}) log.append(e, {&a});
  std::ofstream(dir_ + "/notes.txt") << "not a state file";
  log.remove_before(10);
  EXPECT_FALSE(fs::exists(dir_ + "/1.states"));
  EXPECT_FALSE(fs::exists(dir_ + "/2.states"));
  EXPECT_TRUE(fs::exists(dir_ + "/10.states"));
  EXPECT_TRUE(fs::exists(dir_ + "/11.states"));
  EXPECT_TRUE(fs::exists(dir_ + "/notes.txt"));
  log.remove(10);
  EXPECT_FALSE(fs::exists(dir_ + "/10.states"));
}

TEST_F(EpisodeStateLogTest, AnUnwritableDirectoryIsAnError) {
  EpisodeStateLog log(dir_);
  fs::remove_all(dir_);
  const auto a = state(1);
  EXPECT_THROW(log.append(0, {&a}), std::runtime_error);
}

}  // namespace
}  // namespace surf_reward
