// The reward node's write-ahead journal: every input that changes the learner (transition batches, feedback-round
// requests, labels) is appended and flushed to disk before it is acknowledged. A restarted node replays it
// through the same code and reaches exactly the state it had (the learner is deterministic), so nothing
// acknowledged is lost and no teacher is asked again.
#pragma once

#include <surf_msgs/AddTransitions.h>
#include <surf_msgs/PreferenceLabel.h>
#include <surf_msgs/RunFeedbackRound.h>

#include <cstdio>
#include <string>
#include <vector>

namespace surf_reward {

struct JournalRecord {
  enum Kind : uint8_t { kRun = 'C', kTransitions = 'T', kRound = 'R', kLabel = 'L' } kind = kRun;
  std::string run;                                 // kRun: the run's /surf/config text (first record)
  surf_msgs::AddTransitions::Request transitions;  // kTransitions
  surf_msgs::RunFeedbackRound::Request round;      // kRound
  surf_msgs::PreferenceLabel label;                // kLabel
};

class LearnerJournal {
 public:
  // Reads what `path` holds (empty when the file does not exist); a torn last record (a crash during a write)
  // is dropped and reported in `warning`. Any other damage throws std::runtime_error naming the offset.
  static std::vector<JournalRecord> read(const std::string& path, std::string* warning);

  // Opens `path` for appending (created if missing; a torn tail is cut off first and kept in
  // <path>.torn-at-<offset>).
  explicit LearnerJournal(const std::string& path);
  ~LearnerJournal();
  LearnerJournal(const LearnerJournal&) = delete;
  LearnerJournal& operator=(const LearnerJournal&) = delete;

  // Each returns once the record is on disk (fflush + fsync); throws std::runtime_error otherwise.
  void append_run(const std::string& run_config);
  void append(const surf_msgs::AddTransitions::Request& transitions);
  void append(const surf_msgs::RunFeedbackRound::Request& round);
  void append(const surf_msgs::PreferenceLabel& label);
  const std::string& path() const { return path_; }

 private:
  void write(uint8_t kind, const std::vector<uint8_t>& payload);
  std::string path_;
  std::FILE* file_ = nullptr;
};

}  // namespace surf_reward
