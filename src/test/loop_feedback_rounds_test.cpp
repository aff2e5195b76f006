// A run's feedback.csv read back as rounds, and its labelled store's pairs mapped to them (train_offline
// --checkpoint DIR@ROUNDS, surf_state_coverage).
#include "surf/loop/feedback_rounds.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include <unistd.h>

namespace surf {
namespace {

class FeedbackRounds : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("feedback_rounds_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string write(const std::string& text) {
    const std::string path = (dir_ / "feedback.csv").string();
    std::ofstream(path) << text;
    return path;
  }
  std::filesystem::path dir_;
};

TEST_F(FeedbackRounds, ReadsTheRoundsWhateverTheColumnOrder) {
  const auto rounds = read_feedback_rounds(write("step,asked,labelled,round,seconds\n"
                                                 "10000,10,10,0,1.5\n30000,10,8,1,2\n50000,10,10,2,3\n"));
  ASSERT_EQ(rounds.size(), 3u);
  EXPECT_EQ(rounds[1].round, 1);
  EXPECT_EQ(rounds[1].step, 30000);
  EXPECT_EQ(rounds[1].labelled, 8);
}

TEST_F(FeedbackRounds, MapsEveryPairToItsRound) {
  const std::vector<FeedbackRoundRow> rounds = {{0, 1000, 2}, {1, 2000, 0}, {2, 3000, 3}};
  EXPECT_EQ(round_of_each_pair(rounds, 5, 5, "store"), (std::vector<int>{0, 0, 2, 2, 2}));
}

TEST_F(FeedbackRounds, RefusesWhatCannotBeMatched) {
  const std::vector<FeedbackRoundRow> rounds = {{0, 1000, 10}, {1, 2000, 10}};
  try {
    round_of_each_pair(rounds, 19, 19, "x/labelled_pairs.ckpt");
    FAIL() << "a store short of the rounds' labels was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "x/labelled_pairs.ckpt holds 19 pairs (19 added), feedback.csv's rounds labelled 20: the "
                           "pairs cannot be matched to rounds");
  }
  EXPECT_THROW(round_of_each_pair(rounds, 20, 25, "store"), std::runtime_error);  // overwritten pairs
  EXPECT_THROW(read_feedback_rounds((dir_ / "none.csv").string()), std::runtime_error);
  try {
    read_feedback_rounds(write("round,step,labelled\n0,10000,10\n1,3x,10\n"));
    FAIL() << "a malformed step was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("feedback.csv line 3: '3x' is not an integer"), std::string::npos) << e.what();
  }
  try {
    read_feedback_rounds(write("round,step\n0,10000\n"));
    FAIL() << "a file without the labelled column was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no column 'labelled'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(read_feedback_rounds(write("round,step,labelled\n0,10000\n")), std::runtime_error);  // short row
}

}  // namespace
}  // namespace surf
