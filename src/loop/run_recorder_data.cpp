// RunRecorder's data log (RunRecorderOptions::record_data): <folder>/data/config.yaml and data/run.log, kept in
// step with the checkpoints so that a resumed run's log ends as if it had never stopped.
#include <filesystem>
#include <fstream>

#include "surf/common/check.h"
#include "surf/loop/run_recorder.h"

namespace surf {
namespace fs = std::filesystem;

namespace {

std::string data_folder(const std::string& run) { return run + "/data"; }

}  // namespace

void RunRecorder::require_data_log_supported() const {
  require(!experiment_.config().pixels_run(),
          "--record-data: pixel runs cannot record a data log (their queries are pixel pairs)");
  require(!experiment_.learner() || experiment_.in_process_learner(),
          "--record-data: the reward learner runs in another process (the ROS graph records run.bag instead)");
}

void RunRecorder::open_data_log() {
  const ExperimentConfig& c = experiment_.config();
  const std::string folder = data_folder(options_.folder);
  require(!fs::exists(folder), str("results folder ", options_.folder, " already holds a data log (data/)"));
  fs::create_directories(folder);
  {
    // The bag's /surf/config text, so the reader parses both alike; written aside, then renamed.
    const std::string path = folder + "/" + kRunDataConfigFile, temporary = path + ".tmp";
    std::ofstream out(temporary);
    out << "commit: " << options_.commit << "\nrun_folder: " << options_.folder << "\n" << c.to_yaml();
    out.close();
    require(out.good(), str("cannot write ", temporary));
    fs::rename(temporary, path);
  }
  const TaskSpec& spec = experiment_.task_spec();
  data_ = std::make_unique<RunDataLogWriter>(folder + "/" + kRunDataLogFile, spec.obs_dim, spec.action_dim,
                                             options_.record_states);
  if (experiment_.in_process_learner()) log_model(0, 0, 0);  // the untrained model, as reward_node publishes it
}

void RunRecorder::resume_data_log(const std::map<std::string, std::string>& note) {
  const auto it = note.find(kDataLogNoteKey);
  if (it == note.end()) {
    require(!options_.record_data,
            str("cannot resume ", options_.folder, " with a data log: the run began without one (a log must "
                "hold the run from its first step)"));
    return;
  }
  const std::string folder = data_folder(options_.folder);
  require(fs::exists(folder + "/" + kRunDataConfigFile),
          str("cannot resume ", options_.folder, ": its checkpoint has a data log, but data/", kRunDataConfigFile,
              " is missing"));
  const TaskSpec& spec = experiment_.task_spec();
  data_ = std::make_unique<RunDataLogWriter>(folder + "/" + kRunDataLogFile, std::stoull(it->second),
                                             spec.obs_dim, spec.action_dim);
  options_.record_data = true;
  options_.record_states = data_->states();
}

void RunRecorder::log_model(uint32_t version, uint32_t round, int64_t step) {
  LoggedModel m = model_identity(experiment_.in_process_learner()->ensemble(),
                                 data_folder(options_.folder) + "/.model.tmp");
  m.version = version;
  m.round = round;
  m.step = step;
  data_->model(m);
}

void RunRecorder::on_feedback_answers(int64_t step, const RoundAnswers& a) {
  if (!data_) return;
  const reward::SegmentPairs& q = *a.queries;
  require(q.origins.size() == size_t(q.size()) && a.answers->size() == size_t(q.size()),
          str("data log: feedback round ", a.round, " reports ", q.origins.size(), " origins and ",
              a.answers->size(), " answers for ", q.size(), " queries"));
  for (int i = 0; i < q.size(); ++i) {
    LoggedQuery query;
    query.id = a.first_query_id + uint64_t(i);
    query.round = uint32_t(a.round);
    query.step = step;
    query.origin = q.origins[size_t(i)];
    query.length = uint32_t(a.segment.stored_steps());
    query.label_window_start = uint32_t(a.segment.label_start());
    query.label_window_steps = uint32_t(a.segment.label_steps);
    data_->query(query);
  }
  for (int i = 0; i < q.size(); ++i)
    data_->answer(LoggedAnswer{a.first_query_id + uint64_t(i), uint32_t(a.round), (*a.answers)[size_t(i)], a.teacher});
}

void RunRecorder::on_transition(const TransitionRecord& t) {
  if (data_) data_->transition(t);
}

bool RunRecorder::wants_sim_states() const { return data_ && data_->states(); }

}  // namespace surf
