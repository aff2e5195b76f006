// The HDF5 dataset of recorded runs (docs/datasets.md describes every field): the one place that knows the
// layout, for the writer (export_dataset) and the reader (train_offline --dataset, tests). The layout follows
// Minari's (one group per episode with observations / actions / rewards / terminations / truncations), plus the
// queries, labels and reward-model versions of preference learning, and the runs' resolved configurations.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "recorded_run.h"

namespace surf_reward {

// Root attributes `format` and `layout_version`: a reader refuses any other.
constexpr const char* kDatasetFormat = "surf-ros preference dataset";
constexpr int64_t kDatasetLayoutVersion = 1;

// Group and dataset names (see docs/datasets.md).
namespace dataset_h5 {
constexpr const char* kRuns = "runs";                  // run_<r>: attributes only
constexpr const char* kEpisodes = "episodes";          // episode_<k>
constexpr const char* kQueries = "queries";            // one row per query
constexpr const char* kLabels = "labels";              // one row per label
constexpr const char* kRewardModels = "reward_models";  // one row per reward-model version
constexpr const char* kInfos = "infos";                // per-episode extras
constexpr const char* kStates = "states";              // per-episode simulator states (optional)
std::string run_group(int r);
std::string episode_group(int64_t k);
// Label values in B-Pref's numeric convention (first 0, second 1, equal -1); a SKIP has none and is stored as
// kSkipLabel.
constexpr int8_t kSkipLabel = -2;
// The simulator-state arrays of an episode's `states` group: one row per step, the SimState field's length
// (constant within a task) as columns.
struct StateField {
  const char* name;
  surf_msgs::SimState::_qpos_type surf_msgs::SimState::*member;
};
const std::vector<StateField>& state_fields();
}  // namespace dataset_h5

struct DatasetExportOptions {
  bool states = false;            // write each episode's simulator states (needs runs read with keep_states)
  bool progress = true;           // progress lines with an ETA on stderr
  double progress_every_s = 2.0;  // at most one line per this many seconds
  std::string tool = "export_dataset";
};

struct DatasetExportSummary {
  int runs = 0, episodes = 0, queries = 0, labels = 0, reward_models = 0;
  int64_t steps = 0;
  int incomplete_episodes = 0;     // dropped: gaps or no end (the recording stopped mid-episode)
  int episodes_without_states = 0;  // with --states: episodes some step of which carried no state
};

// Writes every complete episode, query, label and reward-model version of `runs` into `path`, atomically (a
// temporary file in the same folder, renamed at the end; nothing is left on an error). Throws
// std::runtime_error when a query's segment is not in a complete recorded episode or differs from it (queries
// are stored as episode + start + length), when a label names an unknown query, or when writing fails.
DatasetExportSummary write_dataset_h5(const RecordedRuns& runs, const std::string& path,
                                      const DatasetExportOptions& options = {});

// Reads a file written by write_dataset_h5 back into runs (queries with their segments rebuilt from the
// episodes; states when the file has them), ready for BagDataset::from_runs. Throws std::runtime_error naming
// the file and the object for another format or layout version, a missing group, dataset or attribute, a
// shape that does not match, or references out of range.
RecordedRuns read_dataset_h5(const std::string& path);

}  // namespace surf_reward
