// The data log of an in-process run (<run>/data/run.log, written by RunRecorder with record_data): what a
// ROS run's bag holds for export_dataset (every training transition, every query with its segments' origins,
// every answer, each reward-model version's identity) in a small versioned binary file of checksummed,
// length-prefixed records, appended as the run goes. Layout (docs/datasets.md, "The in-process data log"):
//
//   header  "SURFDLOG" | u32 version | u32 obs_dim | u32 action_dim | u32 flags (bit 0: states)
//   record  u32 kind | u32 payload bytes | payload | u64 FNV-1a 64 of kind, bytes and payload
//
// Little-endian, no padding. A crash mid-append leaves a torn last record, which the reader refuses by name;
// a resume cuts the file back to its length at the checkpoint first.
#pragma once

#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include "surf/loop/experiment.h"
#include "surf/reward/segment_pairs.h"
#include "surf/tasks/task.h"
#include "surf/teacher/preference.h"

namespace surf {

constexpr uint32_t kRunDataLogVersion = 1;
constexpr uint64_t kRunDataLogHeaderBytes = 8 + 4 * 4;
// The files of <run>/data/.
constexpr const char* kRunDataLogFile = "run.log";
constexpr const char* kRunDataConfigFile = "config.yaml";  // the /surf/config text: commit, run_folder, config
// The key of the log's length in RunRecorder's checkpoint note.
constexpr const char* kDataLogNoteKey = "data/run.log";

enum class DataRecordKind : uint32_t { kTransition = 1, kQuery = 2, kAnswer = 3, kModel = 4 };

struct LoggedTransition {
  int64_t step = 0;
  int32_t episode = 0, episode_step = 0;
  std::vector<float> obs, action, next_obs;
  double true_reward = 0.0;
  float model_reward = 0.0f;
  bool success = false, time_limit = false, done = false;
  bool has_state = false;
  SimState state;  // before the step; only with has_state (and when read with states)
};

struct LoggedQuery {
  uint64_t id = 0;
  uint32_t round = 0;
  int64_t step = 0;  // the run step the round was asked at
  reward::PairOrigin origin;  // training episode numbers and start steps of both segments
  uint32_t length = 0, label_window_start = 0, label_window_steps = 0;
};

struct LoggedAnswer {
  uint64_t id = 0;
  uint32_t round = 0;
  teacher::Preference choice = teacher::Preference::kSkip;
  std::string teacher;  // the scripted teacher's name
};

struct LoggedModel {
  uint32_t version = 0, round = 0;  // version 0: the untrained model; version r + 1: after round r
  int64_t step = 0;                 // that round's step (0 for version 0)
  uint64_t bytes = 0, fnv1a = 0;    // of the ensemble's checkpoint bytes (what /surf/reward_model carries)
};

struct RunDataLog {
  int obs_dim = 0, action_dim = 0;
  bool states = false;  // the transitions carry states
  std::vector<LoggedTransition> transitions;
  std::vector<LoggedQuery> queries;
  std::vector<LoggedAnswer> answers;
  std::vector<LoggedModel> models;
  int64_t records = 0;
};

// Reads and checks a whole log (`keep_states` false: states are checked but not kept). Throws
// std::runtime_error naming `path` and the byte offset for another format or version, a torn last record
// (an interrupted write), a checksum mismatch or a malformed record.
RunDataLog read_run_data_log(const std::string& path, bool keep_states = true);

class RunDataLogWriter {
 public:
  // A new log at `path` (which must not exist).
  RunDataLogWriter(const std::string& path, int obs_dim, int action_dim, bool states);
  // Continues the log at `path` after cutting it to `length` bytes (its length at the checkpoint); throws if
  // it is shorter, or its header is not this version's or of other dimensions. states() is the header's.
  RunDataLogWriter(const std::string& path, uint64_t length, int obs_dim, int action_dim);

  void transition(const TransitionRecord& t);
  void query(const LoggedQuery& q);
  void answer(const LoggedAnswer& a);
  void model(const LoggedModel& m);
  // Flushes and returns the file's length (for the checkpoint).
  uint64_t flush();
  bool states() const { return states_; }
  const std::string& path() const { return path_; }

 private:
  void append(DataRecordKind kind, const std::string& payload);
  std::string path_;
  int obs_dim_, action_dim_;
  bool states_ = false;
  std::ofstream out_;
  std::string payload_;  // reused per transition
};

// FNV-1a 64 and size of a reward ensemble's checkpoint bytes (RewardEnsemble::save into `scratch`, removed).
LoggedModel model_identity(const reward::RewardEnsemble& ensemble, const std::string& scratch);

}  // namespace surf
