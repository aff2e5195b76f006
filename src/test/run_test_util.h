// Helpers of the tests that run whole experiments in process and compare run folders (loop_resume_test,
// loop_pixel_run_test, loop_pixel_pebble_test, loop_pixel_surf_test): file bytes, CSV rows without their
// wall-clock columns, a fresh scratch folder, recorder options that print nothing, and the resume check.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "surf/loop/experiment.h"
#include "surf/loop/run_recorder.h"

namespace surf::test {

inline std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  EXPECT_TRUE(in.good()) << path;
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// The CSV rows without their last `drop_last_columns` columns (wall_s, a round's seconds: wall-clock times).
inline std::vector<std::string> rows_without_times(const std::string& path, int drop_last_columns = 1) {
  std::istringstream lines(read_bytes(path));
  std::vector<std::string> rows;
  for (std::string line; std::getline(lines, line);) {
    for (int i = 0; i < drop_last_columns; ++i) line = line.substr(0, line.rfind(','));
    rows.push_back(line);
  }
  return rows;
}

// <temp>/<prefix><name>, emptied.
inline std::string fresh_folder(const std::string& prefix, const std::string& name) {
  const std::string folder = (std::filesystem::temp_directory_path() / (prefix + name)).string();
  std::filesystem::remove_all(folder);
  return folder;
}

inline RunRecorderOptions quiet(const std::string& folder, bool resume = false) {
  static std::ostringstream sink;
  RunRecorderOptions options;
  options.folder = folder;
  options.progress_every_s = 0;
  options.progress = &sink;
  options.resume = resume;
  return options;
}

// The resume check: `config` run whole into `whole`, with a final checkpoint; into `resumed` up to step `stop_at`
// (the steps past its last checkpoint are lost), then a fresh Experiment loads that checkpoint (`on_load` sees it
// then), runs to the end and checkpoints.
inline void run_whole_and_resumed(const ExperimentConfig& config, const std::string& whole, const std::string& resumed,
                                  int64_t stop_at, const std::function<void(const Experiment&)>& on_load) {
  {
    Experiment experiment(config);
    RunRecorder recorder(experiment, quiet(whole));
    experiment.run(&recorder);
    recorder.checkpoint();
  }
  {
    Experiment experiment(config);
    RunRecorder recorder(experiment, quiet(resumed));
    while (experiment.step_count() < stop_at) experiment.step(&recorder);
  }
  Experiment experiment(config);
  experiment.load_checkpoint(resumed + "/checkpoint");
  on_load(experiment);
  RunRecorder recorder(experiment, quiet(resumed, /*resume=*/true));
  experiment.run(&recorder);
  recorder.checkpoint();
}

// The two run folders hold the same checkpoint files byte for byte and the same CSV rows (without wall times).
inline void expect_same_run(const std::string& a, const std::string& b, const std::vector<std::string>& checkpoint_files,
                            const std::vector<std::string>& csvs = {"eval.csv", "train.csv", "feedback.csv"}) {
  for (const auto& name : checkpoint_files) {
    const std::string x = read_bytes(a + "/checkpoint/" + name), y = read_bytes(b + "/checkpoint/" + name);
    EXPECT_FALSE(x.empty()) << name;
    EXPECT_TRUE(x == y) << name << " differs after the resume";
  }
  for (const auto& csv : csvs) EXPECT_EQ(rows_without_times(a + "/" + csv), rows_without_times(b + "/" + csv)) << csv;
}

// The tiny pixel preference run of the loop_pixel_* tests: walker-walk at 32x32 frames with tiny networks,
// `steps` agent steps, the first session at step 500 (the first episode has ended) and one every 100 steps after,
// 10 queries each up to 20, segments of 20 steps; then `extra` (later keys win).
inline std::vector<std::string> tiny_pixel_preference_overrides(const std::string& method, int64_t steps,
                                                                int64_t checkpoint_every,
                                                                const std::vector<std::string>& extra = {}) {
  std::vector<std::string> o = {
      "method=" + method, "observation=pixels", "precision=fp32", "task=walker-walk", "steps=" + std::to_string(steps),
      "schedule.seed_steps=500", "schedule.unsup_steps=0", "schedule.eval_every=500", "schedule.eval_episodes=1",
      "schedule.checkpoint_every=" + std::to_string(checkpoint_every), "feedback.budget=20", "feedback.per_round=10",
      "feedback.interval=100", "feedback.segment=20", "pixels.size=32", "pixels.filters=8", "pixels.feature_dim=8",
      "pixels.hidden=32", "pixels.batch=16", "pixels.shift_pad=2", "pixels.replay_capacity=2000",
      "reward.hidden=[16,16]"};
  o.insert(o.end(), extra.begin(), extra.end());
  return o;
}

}  // namespace surf::test
