// Seeded byte flips and truncations of reward_node's write-ahead journal: every damaged journal is either a
// clear error naming the file and the offset, or (damage in the last record, or a cut at a record boundary, as a
// crash leaves it) an exact prefix of the records written, with a warning when bytes were dropped. Never a
// crash, never a record that differs from the one written.
#include <ros/serialization.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "learner_journal.h"
#include "surf/common/rng.h"

namespace surf_reward {
namespace {
namespace fs = std::filesystem;

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

void write_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(bytes.data(), std::streamsize(bytes.size()));
}

template <typename M>
std::string serialized(const M& m) {
  std::string out(ros::serialization::serializationLength(m), '\0');
  ros::serialization::OStream stream(reinterpret_cast<uint8_t*>(out.data()), uint32_t(out.size()));
  ros::serialization::serialize(stream, m);
  return out;
}

// One comparable string per record: its kind and its message's bytes.
std::string fingerprint(const JournalRecord& r) {
  switch (r.kind) {
    case JournalRecord::kRun: return "C" + r.run;
    case JournalRecord::kTransitions: return "T" + serialized(r.transitions);
    case JournalRecord::kRound: return "R" + serialized(r.round);
    case JournalRecord::kLabel: return "L" + serialized(r.label);
  }
  return "?";
}

std::string fresh_path(const std::string& name) {
  const std::string path = (fs::temp_directory_path() / ("surf_journal_corruption_" + name)).string();
  fs::remove(path);
  return path;
}

// A journal as a short run writes it: the run, transition batches, a round request and its labels.
std::vector<size_t> write_journal(const std::string& path) {
  std::vector<size_t> boundaries = {0};
  LearnerJournal journal(path);
  auto mark = [&] { boundaries.push_back(fs::file_size(path)); };
  journal.append_run("commit: test\nrun_folder: /tmp/x\ntask: walker-walk\n");
  mark();
  for (int batch = 0; batch < 3; ++batch) {
    surf_msgs::AddTransitions::Request req;
    for (int i = 0; i < 4; ++i) {
      surf_msgs::Transition t;
      t.step = batch * 4 + i;
      t.obs = {0.5f * i, 1.0f, -2.0f};
      t.next_obs = {0.5f * i + 0.1f, 1.0f, -2.0f};
      t.action = {0.25f, -0.75f};
      t.true_reward = 0.1 * i;
      t.done = i == 3;
      req.transitions.push_back(t);
    }
    journal.append(req);
    mark();
  }
  surf_msgs::RunFeedbackRound::Request round;
  round.step = 12;
  round.max_queries = 3;
  round.recent_true_returns = {1.5, 2.5};
  round.wait = true;
  journal.append(round);
  mark();
  for (int q = 1; q <= 3; ++q) {
    surf_msgs::PreferenceLabel label;
    label.query_id = q;
    label.choice = q % 2;
    label.teacher_kind = surf_msgs::PreferenceLabel::TEACHER_SCRIPTED;
    label.teacher_id = "oracle";
    journal.append(label);
    mark();
  }
  return boundaries;
}

TEST(LearnerJournalCorruption, EveryDamageIsAnErrorOrAReportedExactPrefix) {
  const std::string path = fresh_path("seeded"), damaged = path + ".damaged";
  const std::vector<size_t> boundaries = write_journal(path);
  const std::string intact = read_bytes(path);
  std::string warning;
  std::vector<std::string> written;
  for (const auto& r : LearnerJournal::read(path, &warning)) written.push_back(fingerprint(r));
  ASSERT_TRUE(warning.empty()) << warning;
  ASSERT_EQ(written.size(), 8u);
  const std::set<size_t> boundary_set(boundaries.begin(), boundaries.end());
  const size_t last_record = boundaries[boundaries.size() - 2];

  surf::Rng rng(19);
  int errors = 0, prefixes_with_warning = 0, clean_cuts = 0;
  for (int k = 0; k < 1000; ++k) {
    std::string bytes = intact;
    const bool truncate = rng.integer(0, 2) == 0;
    size_t offset = 0;
    if (truncate) {
      offset = size_t(rng.integer(0, int64_t(intact.size()) - 1));
      bytes.resize(offset);
    } else {
      offset = size_t(rng.integer(0, int64_t(intact.size()) - 1));
      bytes[offset] = char(uint8_t(bytes[offset]) ^ uint8_t(rng.integer(1, 255)));
    }
    const std::string what = (truncate ? "cut at " : "flip at ") + std::to_string(offset);
    write_bytes(damaged, bytes);
    std::vector<JournalRecord> records;
    std::string warn, error;
    try {
      records = LearnerJournal::read(damaged, &warn);
    } catch (const std::exception& e) {
      error = e.what();
    }
    if (!error.empty()) {
      ++errors;
      EXPECT_NE(error.find(damaged), std::string::npos) << what << ": " << error;
      EXPECT_NE(error.find("byte"), std::string::npos) << what << ": " << error;
      continue;
    }
    // Not an error: what was read is exactly the first records written, none altered.
    ASSERT_LT(records.size(), written.size()) << what << " read every record back";
    for (size_t i = 0; i < records.size(); ++i) ASSERT_EQ(fingerprint(records[i]), written[i]) << what << ", record " << i;
    if (truncate && boundary_set.count(offset)) {
      ++clean_cuts;  // exactly what a crash between two records leaves
      EXPECT_TRUE(warn.empty()) << what;
    } else {
      ++prefixes_with_warning;
      EXPECT_FALSE(warn.empty()) << what << " dropped bytes without a warning";
      // A flip is dropped as a torn tail only inside the last record, or in a length field (bytes 1-4 of a
      // record) that now points past the end of the file.
      if (!truncate && offset < last_record) {
        const size_t record_start = *std::prev(boundary_set.upper_bound(offset));
        EXPECT_TRUE(offset >= record_start + 1 && offset <= record_start + 4) << what;
      }
    }
  }
  std::printf("journal corruption: 1000 damaged journals: %d errors, %d reported prefixes, %d cuts at a record "
              "boundary\n", errors, prefixes_with_warning, clean_cuts);
  EXPECT_GT(errors, 300);
  EXPECT_GT(prefixes_with_warning, 30);
  fs::remove(path);
  fs::remove(damaged);
}

TEST(LearnerJournalCorruption, AFlippedKindByteIsAnErrorNotAnotherRecord) {
  // The kind byte is covered by the checksum: a transition batch flipped into a "label" or "round" record
  // used to pass (the payload's checksum held) and be decoded as garbage of the other kind.
  const std::string path = fresh_path("kind");
  const std::vector<size_t> boundaries = write_journal(path);
  const std::string intact = read_bytes(path);
  for (const char kind : {'L', 'R', 'C', 'T', 'X'}) {
    std::string bytes = intact;
    bytes[boundaries[1]] = kind;  // the first transition batch
    write_bytes(path, bytes);
    if (kind == 'T') {
      EXPECT_EQ(LearnerJournal::read(path, nullptr).size(), 8u);
      continue;
    }
    EXPECT_THROW(LearnerJournal::read(path, nullptr), std::runtime_error) << kind;
  }
  fs::remove(path);
}

uint32_t payload_only_fnv1a(const std::string& payload) {
  uint32_t h = 2166136261u;
  for (unsigned char c : payload) h = (h ^ c) * 16777619u;
  return h;
}

TEST(LearnerJournalCorruption, JournalsOfThePayloadOnlyChecksumStillRead) {
  const std::string path = fresh_path("legacy");
  const std::string run = "commit: old\n";
  std::string bytes(1, 'C');
  const uint32_t length = uint32_t(run.size()), checksum = payload_only_fnv1a(run);
  bytes.append(reinterpret_cast<const char*>(&length), 4).append(run).append(reinterpret_cast<const char*>(&checksum), 4);
  write_bytes(path, bytes);
  const auto records = LearnerJournal::read(path, nullptr);
  ASSERT_EQ(records.size(), 1u);
  EXPECT_EQ(records[0].run, run);
  fs::remove(path);
}

TEST(LearnerJournalCorruption, ACutOffTailIsKeptBesideTheJournal) {
  const std::string path = fresh_path("torn");
  write_journal(path);
  const std::string intact = read_bytes(path);
  write_bytes(path, intact.substr(0, intact.size() - 3));  // the last label, torn
  { LearnerJournal reopened(path); }
  const std::string kept = read_bytes(path);
  ASSERT_LT(kept.size(), intact.size() - 3);
  const std::string tail_path = path + ".torn-at-" + std::to_string(kept.size());
  ASSERT_TRUE(fs::exists(tail_path));
  EXPECT_EQ(kept + read_bytes(tail_path), intact.substr(0, intact.size() - 3));
  EXPECT_EQ(LearnerJournal::read(path, nullptr).size(), 7u);
  fs::remove(path);
  fs::remove(tail_path);
}

}  // namespace
}  // namespace surf_reward
