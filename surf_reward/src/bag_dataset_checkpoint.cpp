// BagDataset from a run's learner state (train_offline --checkpoint): the learner's labelled pairs and its episode
// store, for runs made without a bag or a data log (scripts/run and the e2e campaigns): an in-process run's
// checkpoint/, or a graph run's reward_node/ (Experiment::learner_state_location).
#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "bag_dataset.h"
#include "surf/common/check.h"
#include "surf/loop/algorithm_configs.h"
#include "surf/loop/experiment.h"
#include "surf/reward/pair_store.h"
#include "surf/tasks/task.h"

namespace surf_reward {

namespace fs = std::filesystem;
using surf::require;
using surf::str;

namespace {

// The "commit: <hash>" line RunRecorder writes on top of config.yaml ("" when there is none).
std::string commit_line(const std::string& config_file) {
  std::ifstream in(config_file);
  for (std::string line; std::getline(in, line);)
    if (line.rfind("commit: ", 0) == 0) return line.substr(8);
  return "";
}

// Steps [start, start + steps) of every segment of `pairs`.
surf::reward::SegmentPairs window(const surf::reward::SegmentPairs& pairs, int start, int steps) {
  const int n = pairs.size(), length = pairs.length;
  surf::reward::SegmentPairs cut(n, steps, pairs.feature_dim);
  for (int i = 0; i < n; ++i) {
    cut.first.middleRows(static_cast<int64_t>(i) * steps, steps) =
        pairs.first.middleRows(static_cast<int64_t>(i) * length + start, steps);
    cut.second.middleRows(static_cast<int64_t>(i) * steps, steps) =
        pairs.second.middleRows(static_cast<int64_t>(i) * length + start, steps);
    cut.reward_first.row(i) = pairs.reward_first.row(i).segment(start, steps);
    cut.reward_second.row(i) = pairs.reward_second.row(i).segment(start, steps);
  }
  return cut;
}

}  // namespace

BagDataset BagDataset::from_checkpoint(const std::string& run_folder) {
  const auto start = std::chrono::steady_clock::now();
  const std::string config_file = run_folder + "/config.yaml";
  require(fs::exists(config_file), str("no config.yaml in ", run_folder, " (not a run folder)"));
  const surf::ExperimentConfig config = surf::load_resolved_config(config_file);
  const std::string checkpoint = surf::Experiment::learner_state_location(run_folder);
  require(!checkpoint.empty(),
          str("no labelled_pairs.ckpt in ", run_folder, "/checkpoint or ", run_folder, "/reward_node: a ",
              config.method, " run without a preference learner (sac), or one whose first round never completed"));
  const std::string labelled_file = checkpoint + "/labelled_pairs.ckpt";
  const auto spec = surf::make_task(config.task)->spec();
  const int obs_dim = spec.obs_dim, action_dim = spec.action_dim;
  const surf::SegmentGeometry geometry = surf::segment_geometry(config);

  surf::reward::PairStore labelled(geometry.stored_steps(), obs_dim + action_dim, 500000, true);
  labelled.load(labelled_file);
  require(labelled.size() > 0, str(labelled_file, " holds no labelled pair: nothing to train on"));
  std::vector<int64_t> all(static_cast<size_t>(labelled.size()));
  for (int64_t i = 0; i < labelled.size(); ++i) all[static_cast<size_t>(i)] = i;

  BagDataset data(obs_dim, action_dim, config.feedback.pool);
  data.config_ = config;
  data.commit_ = commit_line(config_file);
  data.episodes_.load(checkpoint + "/episodes.ckpt");
  data.pairs_ = labelled.get(all);
  data.judged_pairs_ = window(data.pairs_, geometry.label_start(), geometry.label_steps);
  data.whole_segments_ = true;
  for (int label : labelled.labels(all)) data.preferences_.push_back(surf::teacher::preference_from_label(label));
  for (int64_t i = 0; i < labelled.size(); ++i) data.query_ids_.push_back(static_cast<uint64_t>(i + 1));
  data.label_window_start_ = geometry.label_start();
  data.label_window_steps_ = geometry.label_steps;
  // SKIP answers are not kept in the store, so the labels received are the pairs kept (none are skipped by the
  // scripted oracle of the campaigns).
  data.counts_.bags = data.counts_.runs = 1;
  data.counts_.queries = data.counts_.labels = static_cast<int>(labelled.size());
  data.counts_.episodes = data.episodes_.num_episodes();
  for (int e = 0; e < data.episodes_.num_episodes(); ++e) data.counts_.transitions += data.episodes_.episode_length(e);
  data.source_kind_ = "checkpoint";
  std::ostringstream line;
  line << "  " << checkpoint << ": " << labelled.size() << " labelled pairs (the learner's store at the "
       << (checkpoint == run_folder + "/reward_node" ? "reward node's last round" : "checkpoint") << "), "
       << data.episodes_.num_episodes() << " episodes (its episode store: the run's last " << config.feedback.pool
       << " at most)";
  data.bag_lines_.push_back(line.str());
  data.read_seconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return data;
}

}  // namespace surf_reward
