// The raw reward-learning data of recorded runs, as read from their bags or from an exported dataset file:
// the resolved configuration, every query, label and transition, and the reward models' versions. BagDataset
// is built from these (so the bag path and the HDF5 path train on the same type), and the HDF5 exporter
// writes them.
#pragma once

#include <surf_msgs/PreferenceLabel.h>
#include <surf_msgs/SegmentPairQuery.h>
#include <surf_msgs/SimState.h>

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "surf/loop/experiment_config.h"

namespace surf_reward {

struct QueryRecord {
  surf_msgs::SegmentPairQuery query;
  std::string source;  // the bag (or dataset file) it came from
};

struct LabelRecord {
  surf_msgs::PreferenceLabel label;  // the first one received (resends with the same choice are ignored)
  std::string source;
};

// One environment step (a /surf/transitions message without its header).
struct StepRecord {
  uint32_t episode = 0, episode_step = 0;
  std::vector<float> obs, action, next_obs;
  double true_reward = 0;
  float model_reward = 0;
  bool success = false, time_limit = false, done = false;
  surf_msgs::SimState state;  // only when kept (BagDatasetOptions::keep_states); may be empty
  // Same step data (the state is not compared: it may not have been kept).
  bool operator==(const StepRecord& o) const {
    return episode == o.episode && episode_step == o.episode_step && obs == o.obs && action == o.action &&
           next_obs == o.next_obs && true_reward == o.true_reward && model_reward == o.model_reward &&
           success == o.success && time_limit == o.time_limit && done == o.done;
  }
};

// A /surf/reward_model snapshot's identity (the bytes themselves are not kept).
struct RewardModelRecord {
  uint32_t version = 0, feedback_round = 0;
  uint64_t step = 0;
  std::string format;
  uint64_t bytes = 0;
  uint64_t fnv1a = 0;  // of the snapshot's data (surf/common/fnv1a.h), to tell versions apart
  double stamp = 0.0;  // the message's header time [s]
};

// One recorded run: every source whose /surf/config text is the same.
struct RecordedRun {
  std::string config_text, commit, run_folder;
  surf::ExperimentConfig config;
  std::vector<std::string> sources;
  std::map<uint64_t, QueryRecord> queries;           // by query id
  std::map<uint64_t, LabelRecord> labels;            // by query id
  std::map<uint64_t, StepRecord> steps;              // by run step
  std::map<uint32_t, RewardModelRecord> reward_models;  // by version
  int duplicate_labels = 0;

  // A run from its /surf/config text (metadata lines "commit: ..." and "run_folder: ..." on top); the
  // configuration is parsed with the experiment config's checks. Throws std::runtime_error naming `source`.
  static RecordedRun from_config_text(const std::string& text, const std::string& source);
  std::string source_list() const;
};

// Runs read from several sources (bags, or one dataset file), with a line per source for the report.
struct RecordedRuns {
  std::vector<RecordedRun> runs;
  std::string source_kind = "bag";  // what the sources are, for the report: "bag" or "dataset"
  int sources = 0;
  int64_t messages = 0;            // messages read on the bag contract's topics (0 for a dataset file)
  std::vector<std::string> lines;  // one per source
  double read_seconds = 0.0;
};

// A complete episode rebuilt from a run's steps: consecutive steps 0 .. T-1 of one episode number, the last one
// done.
struct RecordedEpisode {
  uint32_t number = 0;      // the run's episode number (Transition.episode)
  uint64_t first_step = 0;  // the run step of its step 0
  std::vector<const StepRecord*> steps;
};

// The complete episodes of a run in step order; `incomplete` counts the dropped ones (a gap, no end).
std::vector<RecordedEpisode> rebuild_episodes(const RecordedRun& run, int& incomplete);

}  // namespace surf_reward
