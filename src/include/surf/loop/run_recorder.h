// Writes what a run produces into its results folder (CSV files, resolved config, checkpoints) and prints
// progress with an ETA: an observer of Experiment, so the ROS driver and the CLI share it.
#pragma once

#include <fstream>
#include <iosfwd>
#include <map>
#include <memory>
#include <string>

#include "surf/common/folder_lock.h"
#include "surf/loop/experiment.h"
#include "surf/loop/run_data_log.h"
#include "surf/loop/run_eta.h"
#include "surf/loop/run_summary.h"

namespace surf {

struct RunRecorderOptions {
  std::string folder;               // created if missing; must not already hold an eval.csv
  std::string commit = "unknown";   // the source commit, written into config.yaml
  double progress_every_s = 10.0;   // seconds between progress lines (0: none)
  std::ostream* progress = nullptr; // where progress goes (null: std::cout)
  // Continue the run in `folder` whose checkpoint the experiment was just loaded from: config.yaml is kept,
  // the CSV files are cut back to their length at that checkpoint (rows written after it are redone) and
  // appended to.
  bool resume = false;
  // Also write the run's data log into <folder>/data/ (surf/loop/run_data_log.h: transitions, queries,
  // answers, reward-model versions; what export_dataset needs). State runs with the learner in process only.
  // A resume continues the log when the run began with one (this flag is then taken from the checkpoint).
  bool record_data = false;
  bool record_states = false;  // with record_data: each transition's simulator state before the step too
  // With schedule.checkpoint_every > 0: also a checkpoint right after every feedback round (or pixel session), the
  // run's most expensive steps, so that a stop or crash soon after one does not redo it (surf_run; agent_node
  // has its own ~checkpoint_after_round). Checkpoints change no result.
  bool checkpoint_after_round = false;
};

class RunRecorder : public ExperimentObserver {
 public:
  // Creates the folder, locks it (FolderLock) and writes config.yaml; throws std::runtime_error if the folder
  // holds a previous run, FolderInUse if another process holds its lock.
  // In resume mode, throws if the folder lacks config.yaml or a CSV file shorter than the checkpoint says.
  // wall_s columns count the run's time up to the checkpoint plus the time since the resume (the time lost
  // after the last checkpoint and while the run was down is not counted).
  RunRecorder(Experiment& experiment, RunRecorderOptions options);

  void on_episode(const EpisodeSummary& e) override;
  void on_evaluation(const EvaluationSummary& e) override;
  void on_feedback_round(int64_t step, const FeedbackRoundStats& r) override;
  void on_feedback_answers(int64_t step, const RoundAnswers& a) override;
  void on_transition(const TransitionRecord& t) override;
  bool wants_sim_states() const override;
  void on_step(int64_t step, const rl::SacUpdateStats* update) override;
  // A line at most every progress_every_s while a round waits for its teacher or trains the reward model.
  void on_learner_progress(const LearnerProgress& p) override;
  // Saves a checkpoint every schedule.checkpoint_every steps.
  void on_step_end(int64_t steps_done) override;

  // Saves a checkpoint into <folder>/checkpoint (replacing the previous one; with the CSV lengths, so a
  // resume continues the files from there) and prints where and how long it took. Call it between steps.
  void checkpoint();
  // At the end of the run: the summary (run_summary.h) printed to the progress stream and written to
  // <folder>/summary.txt; returns it.
  std::string write_summary();
  const std::string& folder() const { return options_.folder; }
  // The ETA's model of the run (a resumed run's knows the rounds of its feedback.csv).
  const RunEta& eta() const { return eta_; }

 private:
  void progress_line();
  void open_new();
  void open_resumed();
  // The data log's parts (run_recorder_data.cpp): a new log, or the one of the run being resumed.
  void require_data_log_supported() const;  // before anything is written
  void open_data_log();
  void resume_data_log(const std::map<std::string, std::string>& note);
  void log_model(uint32_t version, uint32_t round, int64_t step);
  std::string csv_path(const char* name) const { return options_.folder + "/" + name; }

  Experiment& experiment_;
  RunRecorderOptions options_;
  // Held for the recorder's life: no other process writes (or resumes) this run meanwhile (FolderInUse).
  std::unique_ptr<FolderLock> lock_;
  std::ofstream eval_, train_, feedback_;
  std::unique_ptr<RunDataLogWriter> data_;  // null unless record_data
  double last_progress_ = -1e9;
  RunEta eta_;
  RunOutcome outcome_;                 // evaluations, feedback and time split, for the summary
  // The open round's reward training and teacher time so far (from its progress reports).
  double round_training_seconds_ = 0, round_teacher_seconds_ = 0;
  int64_t start_step_ = 0;   // the step this process began at (a resumed run times its own steps)
  double start_wall_ = 0.0;  // the run's wall seconds then
  double last_eval_mean_ = NAN;
  int64_t last_checkpoint_step_ = 0;
  bool round_ended_ = false;  // a feedback round ended in the current step
  int64_t last_rate_step_ = -1;  // step and run time of the previous progress line (pixel runs' rate)
  double last_rate_time_ = 0.0;
  double last_rate_round_seconds_ = 0.0;  // eta_.process_round_seconds() then
  double critic_loss_ = 0.0, alpha_ = 0.0;
};

// "<results_dir>/<task>-<method>-s<seed>-<UTC yyyymmdd-hhmmss>".
std::string default_run_folder(const ExperimentConfig& config);
// "1h02m", "3m05s", "12s".
std::string format_duration(double seconds);

}  // namespace surf
