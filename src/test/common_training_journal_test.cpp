// The benchmarks' resume journal: what is appended is read back, and a journal that does not belong to the
// run (other settings, a damaged line) is refused instead of mixed into its results.
#include "bench/training_journal.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace surf::bench {
namespace {

class TrainingJournalTest : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = (std::filesystem::temp_directory_path() /
             ("surf_journal_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "_" +
              ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".tsv"))
                .string();
    std::filesystem::remove(path_);
  }
  void TearDown() override { std::filesystem::remove(path_); }
  void write(const std::string& text) { std::ofstream(path_) << text; }
  std::string path_;
};

TEST_F(TrainingJournalTest, AppendedEntriesAreReadBackByTheNextRun) {
  {
    TrainingJournal journal(path_, "iterations=200");
    EXPECT_EQ(journal.size(), 0u);
    EXPECT_EQ(journal.find("a"), nullptr);
    journal.add("seed_index=0 labels=100", {0.87654321, 12.5});
    journal.add("seed_index=1 labels=100", {0.5, 3.0});
    ASSERT_NE(journal.find("seed_index=0 labels=100"), nullptr);
  }
  TrainingJournal resumed(path_, "iterations=200");
  EXPECT_EQ(resumed.size(), 2u);
  const JournalEntry* e = resumed.find("seed_index=0 labels=100");
  ASSERT_NE(e, nullptr);
  EXPECT_DOUBLE_EQ(e->accuracy, 0.87654321);  // 9 significant digits are kept
  EXPECT_DOUBLE_EQ(e->seconds, 12.5);
  EXPECT_EQ(resumed.find("seed_index=2 labels=100"), nullptr);
}

TEST_F(TrainingJournalTest, ARepeatedKeyTakesTheLaterLine) {
  write("k\t0.1\t1\tf\nk\t0.2\t2\tf\n");
  TrainingJournal journal(path_, "f");
  EXPECT_EQ(journal.size(), 1u);
  EXPECT_DOUBLE_EQ(journal.find("k")->accuracy, 0.2);
}

TEST_F(TrainingJournalTest, OtherSettingsAreRefusedAndTheFileIsKept) {
  write("k\t0.1\t1\titerations=100\n");
  try {
    TrainingJournal journal(path_, "iterations=200");
    FAIL() << "expected a refusal";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(":1: written with other settings"), std::string::npos) << e.what();
  }
  std::ifstream in(path_);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "k\t0.1\t1\titerations=100");
}

TEST_F(TrainingJournalTest, DamagedLinesAreRefusedWithTheirLineNumber) {
  write("# comment\nk\t0.1\t1\tf\nk2\t0.1\tf\n");
  EXPECT_THROW(
      {
        try {
          TrainingJournal journal(path_, "f");
        } catch (const std::runtime_error& e) {
          EXPECT_NE(std::string(e.what()).find(":3: expected 4"), std::string::npos) << e.what();
          throw;
        }
      },
      std::runtime_error);
  write("k\t0.1x\t1\tf\n");
  EXPECT_THROW(TrainingJournal(path_, "f"), std::runtime_error);
  write("k\tnope\t1\tf\n");
  EXPECT_THROW(TrainingJournal(path_, "f"), std::runtime_error);
}

TEST_F(TrainingJournalTest, KeysAndSettingsWithTabsAreRejected) {
  EXPECT_THROW(TrainingJournal(path_, "a\tb"), std::invalid_argument);
  TrainingJournal journal(path_, "f");
  EXPECT_THROW(journal.add("a\tb", {0.5, 1.0}), std::invalid_argument);
  EXPECT_EQ(journal.size(), 0u);
}

TEST_F(TrainingJournalTest, AnUnwritableFileIsAnError) {
  TrainingJournal journal((std::filesystem::path(path_) / "no" / "such" / "dir.tsv").string(), "f");
  EXPECT_THROW(journal.add("k", {0.5, 1.0}), std::runtime_error);
}

}  // namespace
}  // namespace surf::bench
