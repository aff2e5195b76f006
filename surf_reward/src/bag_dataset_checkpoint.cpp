// BagDataset from a run's learner state (train_offline --checkpoint): the learner's labelled pairs and its episode
// store, for runs made without a bag or a data log (scripts/run and the e2e campaigns): an in-process run's
// checkpoint/, or a graph run's reward_node/ (Experiment::learner_state_location).
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "bag_dataset.h"
#include "surf/common/check.h"
#include "surf/loop/algorithm_configs.h"
#include "surf/loop/experiment.h"
#include "surf/loop/feedback_rounds.h"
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

BagDataset BagDataset::from_checkpoints(const std::vector<CheckpointSource>& sources) {
  const auto start = std::chrono::steady_clock::now();
  require(!sources.empty(), "from_checkpoints: no source");
  const auto read_config = [](const std::string& run_folder) {
    const std::string config_file = run_folder + "/config.yaml";
    require(fs::exists(config_file), str("no config.yaml in ", run_folder, " (not a run folder)"));
    return surf::load_resolved_config(config_file);
  };
  const surf::ExperimentConfig first = read_config(sources.front().run_folder);
  const auto first_spec = surf::make_task(first.task)->spec();
  BagDataset data(first_spec.obs_dim, first_spec.action_dim, first.feedback.pool);
  const surf::SegmentGeometry geometry = surf::segment_geometry(first);
  int64_t total = 0;
  for (size_t s = 0; s < sources.size(); ++s) {
    const std::string& run_folder = sources[s].run_folder;
    const surf::ExperimentConfig config = s == 0 ? first : read_config(run_folder);
    const std::string checkpoint = surf::Experiment::learner_state_location(run_folder);
    require(!checkpoint.empty(),
            str("no labelled_pairs.ckpt in ", run_folder, "/checkpoint or ", run_folder, "/reward_node: a ",
                config.method, " run without a preference learner (sac), or one whose first round never completed"));
    const std::string labelled_file = checkpoint + "/labelled_pairs.ckpt";
    const auto spec = surf::make_task(config.task)->spec();
    if (s == 0) {
      // The first source's run gives the configuration and the episode store (SURF's unlabelled pairs and the
      // agreement pairs are cut from it).
      data.config_ = config;
      data.commit_ = commit_line(run_folder + "/config.yaml");
      data.episodes_.load(checkpoint + "/episodes.ckpt");
      data.label_window_start_ = geometry.label_start();
      data.label_window_steps_ = geometry.label_steps;
    } else {
      require(config.task == data.config_.task,
              str(run_folder, ": task ", config.task, ", the first source's is ", data.config_.task));
      require(surf::segment_geometry(config) == geometry,
              str(run_folder, ": segments of ", surf::segment_geometry(config).stored_steps(), " stored steps, the ",
                  "first source's have ", geometry.stored_steps(), " (a SURF and a PEBBLE-based run)"));
    }
    surf::reward::PairStore labelled(geometry.stored_steps(), spec.obs_dim + spec.action_dim, 500000, true);
    labelled.load(labelled_file);
    std::vector<int64_t> chosen;
    std::string which;
    if (sources[s].rounds.empty()) {
      for (int64_t i = 0; i < labelled.size(); ++i) chosen.push_back(i);
    } else {
      const auto rounds = surf::read_feedback_rounds(run_folder + "/feedback.csv");
      const std::vector<int> round_of =
          surf::round_of_each_pair(rounds, labelled.size(), labelled.total_added(), labelled_file);
      for (int r : sources[s].rounds)
        require(r >= 0 && r < static_cast<int>(rounds.size()),
                str(run_folder, ": no round ", r, " (its feedback.csv has rounds 0..", int(rounds.size()) - 1, ")"));
      for (int64_t i = 0; i < labelled.size(); ++i)
        if (std::count(sources[s].rounds.begin(), sources[s].rounds.end(), round_of[static_cast<size_t>(i)]))
          chosen.push_back(i);
      std::ostringstream list;
      for (size_t k = 0; k < sources[s].rounds.size(); ++k) list << (k ? "," : "") << sources[s].rounds[k];
      which = " of rounds " + list.str();
    }
    require(!chosen.empty(), str(labelled_file, " holds no labelled pair",
                                 sources[s].rounds.empty() ? "" : " of those rounds", ": nothing to train on"));
    const surf::reward::SegmentPairs pairs = labelled.get(chosen);
    if (s == 0) data.pairs_ = pairs; else data.pairs_.append(pairs);
    for (int label : labelled.labels(chosen)) data.preferences_.push_back(surf::teacher::preference_from_label(label));
    total += static_cast<int64_t>(chosen.size());
    std::ostringstream line;
    line << "  " << checkpoint << ": " << chosen.size() << " labelled pairs" << which
         << " (the learner's store at the "
         << (checkpoint == run_folder + "/reward_node" ? "reward node's last round" : "checkpoint") << ")";
    if (s == 0)
      line << ", " << data.episodes_.num_episodes() << " episodes (its episode store: the run's last "
           << config.feedback.pool << " at most)";
    data.bag_lines_.push_back(line.str());
  }
  data.judged_pairs_ = window(data.pairs_, geometry.label_start(), geometry.label_steps);
  data.whole_segments_ = true;
  for (int64_t i = 0; i < total; ++i) data.query_ids_.push_back(static_cast<uint64_t>(i + 1));
  // SKIP answers are not kept in the store, so the labels received are the pairs kept (none are skipped by the
  // scripted oracle of the campaigns).
  data.counts_.bags = data.counts_.runs = static_cast<int>(sources.size());
  data.counts_.queries = data.counts_.labels = static_cast<int>(total);
  data.counts_.episodes = data.episodes_.num_episodes();
  for (int e = 0; e < data.episodes_.num_episodes(); ++e) data.counts_.transitions += data.episodes_.episode_length(e);
  data.source_kind_ = "checkpoint";
  data.read_seconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return data;
}

}  // namespace surf_reward
