// surf_run: the in-process experiment runner (simulator, agent, reward learner, scripted teacher in one process).
#include <algorithm>
#include <cstring>
#include <string.h>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "surf/common/folder_lock.h"
#include "surf/common/stop_request.h"
#include "surf/loop/config_flags.h"
#include "surf/loop/experiment.h"
#include "surf/loop/experiment_config.h"
#include "surf/loop/memory_forecast.h"
#include "surf/loop/run_recorder.h"

namespace {

const char* kUsage = R"(usage: scripts/run [options]

Runs one experiment of the SURF paper's protocol in one process and writes its results folder:
config.yaml (resolved config + commit), eval.csv, train.csv, feedback.csv, checkpoint/, and (scripts/run)
learning_curve.png. Defaults come from launch/config/experiment.yaml.

%FLAGS%  --preset NAME       paper | fast | smoke (default: the yaml's default_preset)
  --set KEY=VALUE     any other config key, e.g. --set surf.tda=false (repeatable)
  --config FILE       another experiment yaml (default: $SURF_CONFIG or the shipped one)
  --out DIR           results folder (default: <results_dir>/<task>-<method>-s<seed>-<time>)
  --commit HASH       recorded in config.yaml (scripts/run passes git's)
  --progress-every S  seconds between progress lines (default 10; 0 = none)
  --resume DIR        continue the run in DIR from DIR/checkpoint with DIR/config.yaml (no other options
                      but --progress-every and --commit); the CSV files (and a data log) continue from the
                      checkpoint's rows; a run whose checkpoint is at its last step is left as it is
  --record-data       also write the run's data log into DIR/data/ (every transition, query, answer and
                      reward-model version; export it with export_dataset --run DIR; state runs only);
                      not a config setting: config.yaml is the same; a resume continues the log
  --record-states     with --record-data: each transition's simulator state too (about 5x the size)
  --print-config      print the resolved configuration and exit
  -h, --help

A run checkpoints every schedule.checkpoint_every steps and right after each feedback round (0: only at the end).
Ctrl-C or SIGTERM stops the run after the current step (a feedback round in progress ends first) with a
checkpoint there (exit status 130 / 143); --resume continues from that step. A second signal quits at once.
The run holds a lock on its folder (flock) while it runs: a resume or new run into a folder another process
holds (a campaign's run, the same resume typed twice) stops at once (exit status 1) and changes nothing there.
)";

// Steps to the end and writes the final checkpoint, or, on SIGINT / SIGTERM, stops at the next step boundary
// with a checkpoint there: returns 128 + the signal, the shell's status for a process it ended.
// A pixel run's frame replay grows for days: say now when it will not fit (surf/loop/memory_forecast.h).
void warn_if_replay_will_not_fit(const surf::Experiment& experiment) {
  if (!experiment.pixels()) return;
  const std::string warning =
      surf::replay_memory_warning(surf::forecast_frame_replay(experiment), surf::available_memory_bytes());
  if (!warning.empty()) std::cout << "surf_run: " << warning << std::endl;
}

int run_to_end_or_stop(surf::Experiment& experiment, surf::RunRecorder& recorder, const std::string& folder) {
  while (!experiment.finished() && !surf::stop_requested()) experiment.step(&recorder);
  if (!experiment.finished()) {
    recorder.checkpoint();
    const int signal = surf::stop_signal();
    std::cout << "surf_run: stopped by " << strsignal(signal) << " at step " << experiment.step_count() << " of "
              << experiment.config().steps << "; continue with: scripts/run --resume " << folder << std::endl;
    return 128 + signal;
  }
  experiment.finish(&recorder);
  recorder.checkpoint();
  return 0;
}

// surf_run --resume DIR: the run of DIR/config.yaml, continued from DIR/checkpoint.
// The commit config.yaml records (the run's first start), "" if none.
std::string recorded_commit(const std::string& config_file) {
  std::ifstream in(config_file);
  for (std::string line; std::getline(in, line);)
    if (line.rfind("commit: ", 0) == 0) return line.substr(8);
  return "";
}

int resume_run(const std::string& folder, const std::string& commit, double progress_every) {
  const std::string config_file = folder + "/config.yaml";
  if (!std::filesystem::exists(config_file))
    throw std::runtime_error("cannot resume " + folder + ": no config.yaml (not a run folder)");
  const surf::FolderLock lock(folder);  // before reading the checkpoint another process may be writing
  const surf::ExperimentConfig config = surf::load_resolved_config(config_file);
  const std::string started_with = recorded_commit(config_file);
  if (commit != "unknown" && commit != started_with)
    std::cout << "surf_run: warning: the run started at commit " << started_with << ", resumed at " << commit
              << " (config.yaml keeps the first)" << std::endl;
  surf::Experiment experiment(config);
  experiment.load_checkpoint(folder + "/checkpoint");
  if (experiment.finished()) {
    std::cout << "surf_run: " << folder << " has finished already (its checkpoint is at the last step, "
              << config.steps << "); nothing to do" << std::endl;
    std::cout << "RESULTS_DIR " << folder << std::endl;
    return 0;
  }
  surf::RunRecorderOptions options;
  options.folder = folder;
  options.progress_every_s = progress_every;
  options.resume = true;
  options.checkpoint_after_round = true;
  surf::RunRecorder recorder(experiment, options);
  std::cout << "surf_run: resuming " << config.task << " " << config.method << " seed " << config.seed
            << " at step " << experiment.step_count() << " of " << config.steps << " -> " << folder
            << std::endl;
  warn_if_replay_will_not_fit(experiment);
  if (const int stopped = run_to_end_or_stop(experiment, recorder, folder)) return stopped;
  std::cout << "surf_run: done in " << surf::format_duration(experiment.wall_seconds())
            << " (run time, resumed); "
            << "results in " << folder << std::endl;
  std::cout << "RESULTS_DIR " << folder << std::endl;
  recorder.write_summary();
  return 0;
}

// kUsage with the flags of config_flags() in place of %FLAGS%.
std::string usage() {
  std::string flags;
  for (const auto& f : surf::config_flags()) {
    std::string left = "  " + f.flag + " V";
    left.resize(std::max<size_t>(left.size() + 1, 22), ' ');
    flags += left + f.help + " (" + f.key + ")\n";
  }
  std::string text = kUsage;
  text.replace(text.find("%FLAGS%"), 7, flags);
  return text;
}

}  // namespace

int main(int argc, char** argv) {
  surf::install_stop_handlers();
  std::string preset, config_path = surf::default_experiment_config_path(), out, commit = "unknown";
  std::vector<std::string> overrides;
  double progress_every = 10.0;
  bool print_config = false, other_options = false, record_data = false, record_states = false;
  std::string resume;
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string arg = argv[i];
      auto value = [&]() -> std::string {
        if (i + 1 >= argc) throw std::invalid_argument(arg + " needs a value");
        return argv[++i];
      };
      bool mapped = false;
      for (const auto& f : surf::config_flags())
        if (arg == f.flag) {
          overrides.push_back(f.key + "=" + value());
          mapped = true;
        }
      other_options |= mapped;
      if (mapped) continue;
      if (arg == "-h" || arg == "--help") {
        std::cout << usage();
        return 0;
      } else if (arg == "--resume") {
        resume = value();
      } else if (arg == "--preset") {
        preset = value();
        other_options = true;
      } else if (arg == "--set") {
        overrides.push_back(value());
        other_options = true;
      } else if (arg == "--config") {
        config_path = value();
        other_options = true;
      } else if (arg == "--out") {
        out = value();
        other_options = true;
      } else if (arg == "--commit") {
        commit = value();
      } else if (arg == "--progress-every") {
        progress_every = std::stod(value());
      } else if (arg == "--record-data") {
        record_data = other_options = true;
      } else if (arg == "--record-states") {
        record_states = other_options = true;
      } else if (arg == "--print-config") {
        print_config = true;
      } else {
        throw std::invalid_argument("unknown argument '" + arg + "' (see --help)");
      }
    }
    if (!resume.empty()) {
      if (other_options || print_config)
        throw std::invalid_argument(
            "--resume takes its configuration from the run folder: only --progress-every "
            "and --commit may be given with it");
      return resume_run(resume, commit, progress_every);
    }
    const surf::ExperimentConfig config = surf::load_experiment_config(config_path, preset, overrides);
    if (print_config) {
      std::cout << config.to_yaml();
      return 0;
    }
    if (record_states && !record_data) throw std::invalid_argument("--record-states needs --record-data");
    surf::Experiment experiment(config);
    surf::RunRecorderOptions options;
    options.record_data = record_data;
    options.record_states = record_states;
    options.folder = out.empty() ? surf::default_run_folder(config) : out;
    options.commit = commit;
    options.progress_every_s = progress_every;
    options.checkpoint_after_round = true;
    surf::RunRecorder recorder(experiment, options);
    std::cout << "surf_run: " << config.task << " " << config.method << " seed " << config.seed << " preset " << config.preset
              << ", " << config.steps << " steps -> " << options.folder << std::endl;
    warn_if_replay_will_not_fit(experiment);
    if (const int stopped = run_to_end_or_stop(experiment, recorder, options.folder)) return stopped;
    std::cout << "surf_run: done in " << surf::format_duration(experiment.wall_seconds()) << "; results in "
              << options.folder << std::endl;
    std::cout << "RESULTS_DIR " << options.folder << std::endl;
    recorder.write_summary();
  } catch (const std::exception& e) {
    std::cerr << "surf_run: error: " << e.what() << std::endl;
    return 1;
  }
  return 0;
}
