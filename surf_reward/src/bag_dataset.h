// The reward-learning data of recorded runs, rebuilt from their bags (rosbag C++ API, no master): the
// labelled segment pairs (queries + labels) and the training episodes (transitions). Every message is
// checked; bad data is an exception whose message names the bag and the problem.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "recorded_run.h"
#include "surf/loop/experiment_config.h"
#include "surf/reward/episode_store.h"
#include "surf/reward/segment_pairs.h"
#include "surf/teacher/preference.h"

namespace surf_reward {

// The topics of the bag contract (what the split ROS graph records).
constexpr const char* kConfigTopic = "/surf/config";
constexpr const char* kQueriesTopic = "/surf/queries";
constexpr const char* kLabelsTopic = "/surf/labels";
constexpr const char* kTransitionsTopic = "/surf/transitions";
constexpr const char* kRewardModelTopic = "/surf/reward_model";  // read only for exports

struct BagDatasetOptions {
  bool progress = true;           // progress lines with an ETA on stderr while reading big bags
  double progress_every_s = 2.0;  // at most one line per this many seconds
  std::string tool = "train_offline";  // the progress lines' prefix
  bool keep_states = false;            // keep each transition's simulator state (exports with states)
  bool read_reward_models = false;     // read /surf/reward_model's versions (exports)
};

// Every bag's contract topics, grouped into runs by their /surf/config text, each message checked (the errors
// of BagDataset::read). Episodes are not rebuilt yet.
RecordedRuns read_recorded_runs(const std::vector<std::string>& bags, const BagDatasetOptions& options = {});

// What was read, for the report (counts over all bags).
struct BagDatasetCounts {
  int bags = 0;
  int runs = 0;                          // distinct recorded runs (bags of one run share its /surf/config)
  int64_t messages = 0;                  // messages read on the contract's topics
  int queries = 0;                       // distinct queries
  int labels = 0;                        // distinct labels, SKIP included
  int skipped = 0;                       // SKIP labels (dropped)
  int duplicate_labels = 0;              // repeated labels with the same choice (resends; ignored)
  int unanswered_queries = 0;            // queries without a label (not used)
  int queries_without_true_rewards = 0;  // human-teacher queries: true rewards filled from the episodes or 0
  int64_t transitions = 0;               // distinct transitions
  int episodes = 0;                      // complete episodes rebuilt
  int incomplete_episodes = 0;  // episodes with missing steps or no end (e.g. cut by the recording); dropped
};

// One source of BagDataset::from_checkpoints: a run folder and the feedback rounds (indices into its
// feedback.csv) whose labelled pairs to take; none = every pair.
struct CheckpointSource {
  std::string run_folder;
  std::vector<int> rounds;
};

class BagDataset {
 public:
  // Reads every bag. Bags of the same run (same /surf/config text) are merged; bags of different runs must be
  // of the same task. Throws std::runtime_error naming the bag for: unreadable / unindexed / truncated bags
  // (with the `rosbag reindex` hint), missing topics, wrong message types, malformed messages, labels of
  // unknown queries, conflicting duplicate labels, different tasks or label windows.
  static BagDataset read(const std::vector<std::string>& bags, const BagDatasetOptions& options = {});
  // The same from runs read elsewhere (read_recorded_runs, or an exported dataset file: dataset_h5.h).
  static BagDataset from_runs(const RecordedRuns& runs);
  // The same from runs' learner states (bag_dataset_checkpoint.cpp; an in-process run's checkpoint/, a graph
  // run's reward_node/): the labelled pairs of every source (of its `rounds`, by feedback.csv, or all), in
  // source order, and the first source's configuration and episode store (its last feedback.pool episodes); no
  // bag or data log needed. Throws std::runtime_error naming the file for a folder without config.yaml or a
  // checkpoint, a run without a preference learner (sac), sources of different tasks or segment shapes, a
  // round the run did not have, or a damaged file.
  static BagDataset from_checkpoints(const std::vector<CheckpointSource>& sources);

  // The resolved configuration of the first bag's run (task, method, seed, reward / surf settings).
  const surf::ExperimentConfig& config() const { return config_; }
  const std::string& commit() const { return commit_; }
  const std::string& task() const { return config_.task; }
  int obs_dim() const { return obs_dim_; }
  int action_dim() const { return action_dim_; }

  // The labelled pairs (SKIP dropped) in (run, query_id) order with their labels, as the teacher judged them:
  // steps [label_window_start, + label_window_steps) of each recorded segment.
  const surf::reward::SegmentPairs& judged_pairs() const { return judged_pairs_; }
  const std::vector<surf::teacher::Preference>& preferences() const { return preferences_; }
  const std::vector<uint64_t>& query_ids() const { return query_ids_; }
  int label_window_steps() const { return label_window_steps_; }
  // The same pairs as stored by the run: whole recorded segments (60 steps for SURF runs, 50 for PEBBLE).
  // Only when every labelled query has the same shape; bags of PEBBLE and SURF runs together have judged
  // pairs only.
  bool has_whole_segments() const { return whole_segments_; }
  const surf::reward::SegmentPairs& pairs() const { return pairs_; }
  int segment_length() const { return pairs_.length; }
  int label_window_start() const { return label_window_start_; }  // within pairs()'s segments
  // Labels received, SKIP included (SURF's unlabelled pool is unlabelled_ratio times this, as in a run).
  int labels_received() const { return counts_.labels; }

  // The complete training episodes of every run, in (run, episode) order; empty without /surf/transitions.
  const surf::reward::EpisodeStore& episodes() const { return episodes_; }
  bool has_transitions() const { return counts_.transitions > 0; }

  const BagDatasetCounts& counts() const { return counts_; }
  double read_seconds() const { return read_seconds_; }
  // One line per source (bag or dataset file) and the totals, for the report.
  std::string summary() const;

 private:
  BagDataset(int obs_dim, int action_dim, int max_episodes);

  surf::ExperimentConfig config_;
  std::string commit_;
  int obs_dim_ = 0, action_dim_ = 0;
  surf::reward::SegmentPairs pairs_, judged_pairs_;
  bool whole_segments_ = true;
  std::vector<surf::teacher::Preference> preferences_;
  std::vector<uint64_t> query_ids_;
  int label_window_start_ = 0, label_window_steps_ = 0;
  surf::reward::EpisodeStore episodes_;
  BagDatasetCounts counts_;
  double read_seconds_ = 0.0;
  std::string source_kind_ = "bag";
  std::vector<std::string> bag_lines_;
};

// The text every unreadable-bag error carries: how to repair it.
std::string reindex_hint(const std::string& bag);

}  // namespace surf_reward
