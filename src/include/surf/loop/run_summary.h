// The lines a user sees at the end of a run (in process and through the graph): final and best evaluation,
// feedback asked and labelled, where the wall time went, and the run folder with the commands that use it.
// Also written to <run folder>/summary.txt.
#pragma once

#include <cstdint>
#include <string>

#include "surf/loop/experiment.h"

namespace surf {

struct RunOutcome {
  ExperimentConfig config;
  std::string folder;
  int64_t steps = 0;
  double wall_seconds = 0.0;  // the whole run's: a resumed run's counts the time up to its checkpoint too
  int64_t resumed_at_step = 0;     // the step this process began at (0: not resumed)
  double process_seconds = 0.0;    // this process's wall time, the whole of `time` and the two below
  TimeSplit time;                  // this process's (not kept in checkpoints)
  // Of the feedback rounds' time (time.feedback_rounds): reward-model training and the teacher's answers, from the
  // learner's progress reports; the rest is query sampling, model scoring and messaging.
  double reward_training_seconds = 0.0, teacher_seconds = 0.0;
  bool evaluated = false;
  EvaluationSummary last;       // valid when evaluated
  double best_mean = 0.0;       // the best evaluation's mean return (valid when evaluated)
  int64_t best_step = 0;
  double best_success = 0.0;    // the best success rate in % (tasks with a success flag)
  int asked = 0, labelled = 0, rounds = 0;
};

// True for tasks that report success (Meta-world: names "mw-..."); their summaries and plots show success rates.
bool task_has_success(const std::string& task);

std::string format_run_summary(const RunOutcome& outcome);

}  // namespace surf
