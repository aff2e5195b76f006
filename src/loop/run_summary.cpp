#include "surf/loop/run_summary.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "surf/loop/run_recorder.h"

namespace surf {

bool task_has_success(const std::string& task) { return task.rfind("mw-", 0) == 0; }

namespace {

std::string share(double part, double whole) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%s (%.0f %%)", format_duration(part).c_str(),
                whole > 0 ? 100.0 * part / whole : 0.0);
  return buffer;
}

}  // namespace

std::string format_run_summary(const RunOutcome& o) {
  const ExperimentConfig& c = o.config;
  const bool success = task_has_success(c.task);
  std::ostringstream out;
  char line[256];
  out << "== run finished: " << c.task << " " << c.method << " seed " << c.seed << " (preset " << c.preset << "), "
      << o.steps << " steps in " << format_duration(o.wall_seconds) << "\n";
  if (o.evaluated) {
    std::snprintf(line, sizeof line, "final evaluation  %.1f +- %.1f at step %lld (%zu episode%s)", o.last.mean_return,
                  o.last.std_return, static_cast<long long>(o.last.step), o.last.returns.size(),
                  o.last.returns.size() == 1 ? "" : "s");
    out << line;
    if (success) out << ", success " << o.last.success_rate << " %";
    std::snprintf(line, sizeof line, "\nbest evaluation   %.1f at step %lld", o.best_mean,
                  static_cast<long long>(o.best_step));
    out << line;
    if (success) out << "; best success rate " << o.best_success << " %";
    out << "\n";
  } else {
    out << "final evaluation  none (no evaluation step reached)\n";
  }
  if (c.method != "sac")
    out << "feedback          " << o.asked << " queries asked of " << c.feedback.budget << ", " << o.labelled
        << " labelled, in " << o.rounds << " rounds\n";
  // The split is this process's: a resumed run's earlier processes kept no split, so it covers the time since the
  // resume, which the line says (before 2026-12-24 it was divided by the whole run's time, leaving "other" the rest).
  const TimeSplit& t = o.time;
  const double whole = o.process_seconds;
  const double other = std::max(0.0, whole - t.simulation - t.agent_updates - t.feedback_rounds - t.evaluation);
  out << "wall time         " << format_duration(o.wall_seconds);
  if (o.resumed_at_step > 0)
    out << " in all; since the resume at step " << o.resumed_at_step << ", " << format_duration(whole);
  out << ": simulation " << share(t.simulation, whole) << ", agent updates " << share(t.agent_updates, whole);
  if (c.method != "sac") {
    const double rest = std::max(0.0, t.feedback_rounds - o.reward_training_seconds - o.teacher_seconds);
    out << ", reward learning " << share(o.reward_training_seconds, whole) << ", waiting for the teacher "
        << share(o.teacher_seconds, whole) << ", queries and model scoring " << share(rest, whole);
  }
  out << ", evaluation " << share(t.evaluation, whole) << ", other " << share(other, whole) << "\n";
  out << "run folder        " << o.folder << "\n";
  out << "  plot            " << o.folder << "/learning_curve.png (redraw: /usr/bin/python3 scripts/lib/plot_runs.py "
      << o.folder << ")\n";
  out << "  compare seeds   /usr/bin/python3 scripts/lib/plot_runs.py " << o.folder << " <other run folders> --out "
      << "seeds.png   (or scripts/multiseed)\n";
  if (c.method != "sac") {
    if (std::filesystem::exists(o.folder + "/run.bag"))
      out << "  train offline   rosrun surf_reward train_offline --bag " << o.folder << "/run.bag --method "
          << c.learner_method() << " --out " << o.folder << "-offline\n";
    if (std::filesystem::exists(o.folder + "/checkpoint/episodes.ckpt"))
      out << "  score the model rosrun surf_core surf_score_reward --model " << o.folder << " --episodes " << o.folder
          << "/checkpoint/episodes.ckpt\n";
  }
  return out.str();
}

}  // namespace surf
