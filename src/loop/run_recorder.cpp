#include "surf/loop/run_recorder.h"

#include <cmath>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <iomanip>
#include <iostream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "surf/common/check.h"

namespace surf {
namespace fs = std::filesystem;

std::string format_duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  const long s = static_cast<long>(std::lround(seconds));
  char buffer[32];
  if (s >= 3600) {
    std::snprintf(buffer, sizeof buffer, "%ldh%02ldm", s / 3600, (s % 3600) / 60);
  } else if (s >= 60) {
    std::snprintf(buffer, sizeof buffer, "%ldm%02lds", s / 60, s % 60);
  } else {
    std::snprintf(buffer, sizeof buffer, "%lds", s);
  }
  return buffer;
}

std::string default_run_folder(const ExperimentConfig& c) {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  std::ostringstream name;
  name << c.results_dir << "/" << c.task << "-" << c.method << "-s" << c.seed << "-" << std::put_time(&tm, "%Y%m%d-%H%M%S");
  return name.str();
}

namespace {

const char* const kCsvFiles[] = {"eval.csv", "train.csv", "feedback.csv"};
// Their header lines, in kCsvFiles order.
const char* const kCsvHeaders[] = {
    "step,mean_return,std_return,success_rate,total_feedback,labelled_feedback,wall_s",
    "episode,step,true_return,model_return,success,diverged,critic_loss,alpha,wall_s",
    "round,step,asked,labelled,total_feedback,labelled_feedback,unlabelled_pairs,teacher_agreement,reward_steps,"
    "reward_epochs,train_accuracy,labelled_loss,unlabelled_loss,confident_fraction,model_accuracy_before,"
    "model_accuracy_after,query_model_accuracy,query_reward_gap,query_episode_age,label_distance,seconds"};  // the wall time last, as in the other files

// The recorder's part of a checkpoint note: "key value" lines.
std::map<std::string, std::string> parse_note(const std::string& note) {
  std::map<std::string, std::string> values;
  std::istringstream lines(note);
  std::string key, value;
  while (lines >> key >> value) values[key] = value;
  return values;
}

}  // namespace

RunRecorder::RunRecorder(Experiment& experiment, RunRecorderOptions options)
    : experiment_(experiment),
      options_(std::move(options)),
      eta_(experiment.config()),
      start_step_(experiment.step_count()),
      start_wall_(experiment.wall_seconds()) {
  require(!options_.folder.empty(), "run recorder: empty results folder");
  if (options_.resume) {
    open_resumed();
  } else {
    open_new();
  }
}

void RunRecorder::open_new() {
  if (options_.record_data) require_data_log_supported();  // e.g. a pixel run, before anything is written
  fs::create_directories(options_.folder);
  lock_ = std::make_unique<FolderLock>(options_.folder);
  if (fs::exists(options_.folder + "/eval.csv"))
    throw std::runtime_error(str("results folder ", options_.folder, " already holds a run (eval.csv); choose another"));
  if (options_.record_data) open_data_log();
  {
    std::ofstream config(options_.folder + "/config.yaml");
    config << "# resolved configuration of this run\ncommit: " << options_.commit << "\n"
           << experiment_.config().to_yaml();
    require(config.good(), str("cannot write ", options_.folder, "/config.yaml"));
  }
  eval_.open(csv_path("eval.csv"));
  train_.open(csv_path("train.csv"));
  feedback_.open(csv_path("feedback.csv"));
  require(eval_.good() && train_.good() && feedback_.good(), str("cannot write CSV files in ", options_.folder));
  eval_ << kCsvHeaders[0] << "\n" << std::flush;
  train_ << kCsvHeaders[1] << "\n" << std::flush;
  feedback_ << kCsvHeaders[2] << "\n" << std::flush;
}

void RunRecorder::open_resumed() {
  require(fs::exists(options_.folder + "/config.yaml"),
          str("cannot resume ", options_.folder, ": no config.yaml (not a run folder)"));
  lock_ = std::make_unique<FolderLock>(options_.folder);
  const auto note = parse_note(experiment_.checkpoint_note());
  resume_data_log(note);  // first: a refused log leaves the CSV files as they are
  for (size_t f = 0; f < std::size(kCsvFiles); ++f) {
    const char* name = kCsvFiles[f];
    const std::string path = csv_path(name);
    const auto it = note.find(name);
    require(it != note.end(),
            str("cannot resume ", options_.folder, ": the checkpoint does not record the length of ", name,
                " (not saved by a RunRecorder)"));
    const uintmax_t length = std::stoull(it->second);
    require(fs::exists(path) && fs::file_size(path) >= length,
            str("cannot resume ", options_.folder, ": ", name, " is missing or shorter (",
                fs::exists(path) ? fs::file_size(path) : 0, " bytes) than at the checkpoint (", length,
                " bytes)"));
    std::string header;
    {
      std::ifstream in(path);
      std::getline(in, header);
    }
    require(header == kCsvHeaders[f],
            str("cannot resume ", options_.folder, ": ", name, " has other columns than this version writes ",
                "(written by another version: resume with the commit in its config.yaml)"));
    fs::resize_file(path, length);  // rows written after the checkpoint are redone
  }
  eval_.open(csv_path("eval.csv"), std::ios::app);
  train_.open(csv_path("train.csv"), std::ios::app);
  feedback_.open(csv_path("feedback.csv"), std::ios::app);
  require(eval_.good() && train_.good() && feedback_.good(),
          str("cannot append to CSV files in ", options_.folder));
  // The ETA's round costs: the rounds before the resume, from their feedback.csv rows (reward_steps, the
  // feedback totals and seconds, the last column).
  {
    std::ifstream in(csv_path("feedback.csv"));
    std::string line;
    std::getline(in, line);  // the header, checked above
    while (std::getline(in, line)) {
      std::vector<std::string> cell;
      std::stringstream fields(line);
      for (std::string f; std::getline(fields, f, ',');) cell.push_back(f);
      require(cell.size() == 21, str("cannot resume ", options_.folder, ": feedback.csv row '", line, "' has ",
                                     cell.size(), " columns, not 21"));
      FeedbackRoundStats r;
      r.total_feedback = std::stoi(cell[4]);
      r.labelled_feedback = std::stoi(cell[5]);
      r.update.steps = std::stoll(cell[8]);
      r.seconds = std::stod(cell[20]);
      eta_.add_round(r, /*this_process=*/false);
    }
  }
  // train.csv rows carry the last update's critic loss and alpha: continue them exactly.
  if (note.count("critic_loss")) critic_loss_ = std::stod(note.at("critic_loss"));
  if (note.count("alpha")) alpha_ = std::stod(note.at("alpha"));
  last_checkpoint_step_ = experiment_.step_count();
}

void RunRecorder::on_episode(const EpisodeSummary& e) {
  train_ << e.episode << "," << e.step << "," << e.true_return << "," << e.model_return << "," << e.success << ","
         << e.diverged << "," << critic_loss_ << "," << alpha_ << "," << experiment_.wall_seconds() << "\n"
         << std::flush;
}

void RunRecorder::on_evaluation(const EvaluationSummary& e) {
  last_eval_mean_ = e.mean_return;
  eval_ << e.step << "," << e.mean_return << "," << e.std_return << "," << e.success_rate << "," << e.total_feedback
        << "," << e.labelled_feedback << "," << e.wall_seconds << "\n"
        << std::flush;
  std::ostream& out = options_.progress ? *options_.progress : std::cout;
  out << "eval @ " << e.step << ": return " << std::fixed << std::setprecision(1) << e.mean_return << " +- "
      << e.std_return << " over " << e.returns.size() << " episodes" << std::defaultfloat << std::endl;
}

void RunRecorder::on_feedback_round(int64_t step, const FeedbackRoundStats& r) {
  round_ended_ = true;
  feedback_ << r.round << "," << step << "," << r.asked << "," << r.labelled << "," << r.total_feedback << ","
            << r.labelled_feedback << "," << r.unlabelled_pairs << "," << r.teacher_agreement << "," << r.update.steps
            << "," << r.update.epochs << "," << r.update.accuracy << "," << r.update.labelled_loss << ","
            << r.update.unlabelled_loss << "," << r.update.confident_fraction << "," << r.model_accuracy_before << ","
            << r.model_accuracy_after << "," << r.query_model_accuracy << "," << r.query_reward_gap << ","
            << r.query_episode_age << "," << r.label_distance << "," << r.seconds << "\n"
            << std::flush;
  if (data_ && experiment_.in_process_learner()) log_model(uint32_t(r.round) + 1, uint32_t(r.round), step);
  eta_.add_round(r);
  outcome_.reward_training_seconds += round_training_seconds_;
  outcome_.teacher_seconds += round_teacher_seconds_;
  round_training_seconds_ = round_teacher_seconds_ = 0;
  outcome_.rounds = r.round + 1;
  std::ostream& out = options_.progress ? *options_.progress : std::cout;
  out << "feedback round " << r.round << " @ " << step << ": " << r.labelled << "/" << r.asked << " labelled, total "
      << r.total_feedback << "; reward model " << r.update.steps << " steps, train accuracy " << std::setprecision(3)
      << r.update.accuracy << std::defaultfloat << " (" << format_duration(r.seconds) << ")" << std::endl;
}

void RunRecorder::on_step(int64_t /*step*/, const rl::SacUpdateStats* update) {
  if (update) {
    critic_loss_ = update->critic_loss;
    alpha_ = update->alpha;
  }
  if (options_.progress_every_s > 0) {
    const double now = experiment_.wall_seconds();
    if (now - last_progress_ >= options_.progress_every_s) {
      last_progress_ = now;
      progress_line();
    }
  }
}

void RunRecorder::on_learner_progress(const LearnerProgress& p) {
  if (p.stage == LearnerStage::kTraining) round_training_seconds_ = p.stage_seconds;
  if (p.stage == LearnerStage::kTeacher) round_teacher_seconds_ = p.stage_seconds;
  if (options_.progress_every_s <= 0) return;
  const double now = experiment_.wall_seconds();
  if (now - last_progress_ < options_.progress_every_s) return;
  last_progress_ = now;
  const auto& c = experiment_.config();
  std::ostream& out = options_.progress ? *options_.progress : std::cout;
  out << "[" << c.task << " " << c.method << " s" << c.seed << "] feedback round " << p.round + 1 << "/"
      << eta_.rounds_planned() << " @ " << experiment_.step_count() << ": ";
  if (p.stage == LearnerStage::kTeacher) {
    out << "teacher " << p.answered << "/" << p.asked << " answered (" << format_duration(p.stage_seconds) << ")";
  } else {
    out << "training the reward model " << p.steps_done << "/" << p.steps_planned << " steps, accuracy "
        << std::fixed << std::setprecision(3) << p.accuracy << std::defaultfloat << ", ETA "
        << format_duration(p.eta_seconds());
  }
  out << std::endl;
}

void RunRecorder::on_step_end(int64_t steps_done) {
  const int64_t every = experiment_.config().schedule.checkpoint_every;
  // Not at the last step: the run's final checkpoint follows finish() (surf_run, the agent node).
  const bool after_round = round_ended_ && options_.checkpoint_after_round;
  round_ended_ = false;
  if (every > 0 && (steps_done % every == 0 || after_round) && steps_done != last_checkpoint_step_ &&
      !experiment_.finished()) {
    last_checkpoint_step_ = steps_done;
    checkpoint();
  }
}

void RunRecorder::progress_line() {
  const auto& c = experiment_.config();
  const int64_t step = experiment_.step_count();
  const double elapsed = experiment_.wall_seconds();
  double rate = elapsed > 0 ? step / elapsed : 0.0;
  double eta = rate > 0 ? (c.steps - step) / rate : NAN;
  if (c.pixels_run()) {
    // A full-size pixel step costs ~1000x more once DrQ-v2 updates start (seed_steps): its rate is the one since the
    // previous progress line, without the sessions run in between, so the ETA follows the current phase; the
    // sessions still to come are added at their measured cost.
    const double sessions = eta_.process_round_seconds();
    const double stepping = (elapsed - last_rate_time_) - (sessions - last_rate_round_seconds_);
    if (last_rate_step_ >= 0 && step > last_rate_step_ && stepping > 0) rate = (step - last_rate_step_) / stepping;
    last_rate_step_ = step;
    last_rate_time_ = elapsed;
    last_rate_round_seconds_ = sessions;
    eta = rate > 0 ? (c.steps - step) / rate + eta_.rounds_left_seconds(step) : NAN;
  } else {
    // State runs: the steps left at this process's rate outside feedback rounds, plus the rounds still to come at
    // their measured cost (surf/loop/run_eta.h).
    const double counted = eta_.remaining_seconds(step, elapsed - start_wall_, start_step_);
    if (std::isfinite(counted)) eta = counted;
    // The rate shown is that one too (not the whole run's mean, which the reward rounds pull far down).
    const double stepping = elapsed - start_wall_ - eta_.process_round_seconds();
    if (step > start_step_ && stepping > 0) rate = (step - start_step_) / stepping;
  }
  std::ostream& out = options_.progress ? *options_.progress : std::cout;
  out << "[" << c.task << " " << c.method << " s" << c.seed << "] step " << step << "/" << c.steps << " ("
      << std::fixed << std::setprecision(1) << 100.0 * step / c.steps << "%) " << to_string(experiment_.phase())
      << " | " << std::setprecision(c.pixels_run() ? 2 : 0) << rate << " steps/s";
  // A pixel run's steps are agent steps: DrQ-v2 counts frames (action_repeat control steps each).
  if (c.pixels_run()) out << " (" << rate * c.pixels.action_repeat << " frames/s)";
  out << " | elapsed " << format_duration(elapsed) << " | ETA "
      << format_duration(eta);
  if (std::isfinite(last_eval_mean_)) out << " | last eval " << std::setprecision(1) << last_eval_mean_;
  if (c.method != "sac") out << " | feedback " << experiment_.total_feedback() << "/" << c.feedback.budget;
  out << std::defaultfloat << std::endl;
}

std::string RunRecorder::write_summary() {
  RunOutcome o = outcome_;
  o.config = experiment_.config();
  o.folder = options_.folder;
  o.steps = experiment_.step_count();
  o.wall_seconds = experiment_.wall_seconds();
  o.resumed_at_step = start_step_;
  o.process_seconds = o.wall_seconds - start_wall_;
  o.time = experiment_.time_split();
  o.asked = experiment_.total_feedback();
  o.labelled = experiment_.labelled_feedback();
  if (auto* learner = experiment_.learner()) o.rounds = learner->rounds();
  // Evaluations from eval.csv, so a resumed run's summary covers the rows written before its resume too.
  eval_.flush();
  std::ifstream csv(csv_path("eval.csv"));
  std::string row;
  std::getline(csv, row);  // header
  while (std::getline(csv, row)) {
    std::istringstream fields(row);
    std::string step, mean, std_dev, success;
    std::getline(fields, step, ',');
    std::getline(fields, mean, ',');
    std::getline(fields, std_dev, ',');
    std::getline(fields, success, ',');
    EvaluationSummary e;
    e.step = std::stoll(step);
    e.mean_return = std::stod(mean);
    e.std_return = std::stod(std_dev);
    e.success_rate = std::stod(success);
    e.returns.assign(experiment_.config().schedule.eval_episodes, 0.0);  // only the count is shown
    if (!o.evaluated || e.mean_return > o.best_mean) {
      o.best_mean = e.mean_return;
      o.best_step = e.step;
    }
    if (!o.evaluated || e.success_rate > o.best_success) o.best_success = e.success_rate;
    o.evaluated = true;
    o.last = e;
  }
  const std::string text = format_run_summary(o);
  std::ofstream(options_.folder + "/summary.txt") << text;
  std::ostream& out = options_.progress ? *options_.progress : std::cout;
  out << text << std::flush;
  return text;
}

void RunRecorder::checkpoint() {
  const std::string dir = options_.folder + "/checkpoint";
  const double start = experiment_.wall_seconds();
  std::ostringstream note;
  note << std::setprecision(17);
  for (std::ofstream* file : {&eval_, &train_, &feedback_}) file->flush();
  for (const char* name : kCsvFiles) note << name << " " << fs::file_size(csv_path(name)) << "\n";
  if (data_) note << kDataLogNoteKey << " " << data_->flush() << "\n";
  note << "critic_loss " << critic_loss_ << "\nalpha " << alpha_ << "\n";
  experiment_.save_checkpoint(dir, note.str());
  std::ostream& out = options_.progress ? *options_.progress : std::cout;
  out << "checkpoint @ " << experiment_.step_count() << " -> " << dir << " (" << std::fixed
      << std::setprecision(1) << experiment_.wall_seconds() - start << " s)" << std::defaultfloat
      << std::endl;
}

}  // namespace surf
