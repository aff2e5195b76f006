// Writes what a run produces into its results folder (CSV files, resolved config, checkpoints) and prints
// progress with an ETA: an observer of Experiment, so the ROS driver and the CLI share it.
#pragma once

#include <fstream>
#include <iosfwd>
#include <string>

#include "surf/loop/experiment.h"

namespace surf {

struct RunRecorderOptions {
  std::string folder;               // created if missing; must not already hold an eval.csv
  std::string commit = "unknown";   // the source commit, written into config.yaml
  double progress_every_s = 10.0;   // seconds between progress lines (0: none)
  std::ostream* progress = nullptr; // where progress goes (null: std::cout)
};

class RunRecorder : public ExperimentObserver {
 public:
  // Creates the folder and writes config.yaml; throws std::runtime_error if the folder holds a previous run.
  RunRecorder(Experiment& experiment, RunRecorderOptions options);

  void on_episode(const EpisodeSummary& e) override;
  void on_evaluation(const EvaluationSummary& e) override;
  void on_feedback_round(int64_t step, const FeedbackRoundStats& r) override;
  void on_step(int64_t step, const rl::SacUpdateStats* update) override;

  // Saves a checkpoint into <folder>/checkpoint (overwritten each time) and prints where.
  void checkpoint();
  const std::string& folder() const { return options_.folder; }

 private:
  void progress_line();

  Experiment& experiment_;
  RunRecorderOptions options_;
  std::ofstream eval_, train_, feedback_;
  double last_progress_ = -1e9;
  double last_eval_mean_ = NAN;
  int64_t last_checkpoint_step_ = 0;
  double critic_loss_ = 0.0, alpha_ = 0.0;
};

// "<results_dir>/<task>-<method>-s<seed>-<UTC yyyymmdd-hhmmss>".
std::string default_run_folder(const ExperimentConfig& config);
// "1h02m", "3m05s", "12s".
std::string format_duration(double seconds);

}  // namespace surf
