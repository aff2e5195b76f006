// Experiment::save_checkpoint / load_checkpoint: the complete state of an in-process run, so that a run
// continued from a checkpoint ends byte-identical to the uninterrupted one (docs/loop.md, "Resuming").
#include <algorithm>
#include <filesystem>
#include <sstream>
#include <stdexcept>

#include "loop/experiment_state.h"
#include "loop/pixel_run.h"
#include "surf/common/check.h"
#include "surf/loop/experiment.h"
#include "surf/loop/preference_learner.h"
#include "surf/loop/proximal_behaviour.h"
#include "surf/nn/serialize.h"

namespace surf {
namespace fs = std::filesystem;
namespace {

constexpr uint32_t kExperimentStateVersion = 1;
const char* const kManifest = "experiment.ckpt";  // written last: its presence marks a complete checkpoint

void write_doubles(nn::BinaryWriter& out, const std::string& tag, const std::vector<double>& values) {
  out.bytes(tag, std::string(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(double)));
}

std::vector<double> read_doubles(nn::BinaryReader& in, const std::string& tag, const std::string& path) {
  const std::string raw = in.bytes(tag);
  if (raw.size() % sizeof(double) != 0)
    throw std::runtime_error(
        str("checkpoint '", path, "': field ", tag, " is not a whole number of doubles"));
  std::vector<double> values(raw.size() / sizeof(double));
  std::copy(raw.begin(), raw.end(), reinterpret_cast<char*>(values.data()));
  return values;
}

// The first line where two yaml texts differ, for a readable mismatch message.
std::string first_difference(const std::string& saved, const std::string& current) {
  std::istringstream a(saved), b(current);
  std::string la, lb;
  while (true) {
    const bool ga = static_cast<bool>(std::getline(a, la)), gb = static_cast<bool>(std::getline(b, lb));
    if (!ga && !gb) return "?";
    if (!ga || !gb || la != lb)
      return str("checkpoint has '", ga ? la : "<end>", "', this run '", gb ? lb : "<end>", "'");
  }
}

// Regular files of `folder` except the manifest, sorted, with their sizes (what one save wrote into a fresh
// folder).
std::vector<std::pair<std::string, uint64_t>> checkpoint_files(const std::string& folder) {
  std::vector<std::pair<std::string, uint64_t>> files;
  for (const auto& entry : fs::directory_iterator(folder))
    if (entry.is_regular_file() && entry.path().filename() != kManifest)
      files.emplace_back(entry.path().filename().string(), entry.file_size());
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace

void write_sim_state(nn::BinaryWriter& out, const SimState& s) {
  out.text("task", s.task);
  out.f64("time", s.time);
  write_doubles(out, "qpos", s.qpos);
  write_doubles(out, "qvel", s.qvel);
  write_doubles(out, "act", s.act);
  write_doubles(out, "ctrl", s.ctrl);
  write_doubles(out, "qacc_warmstart", s.qacc_warmstart);
  write_doubles(out, "qfrc_applied", s.qfrc_applied);
  write_doubles(out, "xfrc_applied", s.xfrc_applied);
  write_doubles(out, "mocap_pos", s.mocap_pos);
  write_doubles(out, "mocap_quat", s.mocap_quat);
  write_doubles(out, "userdata", s.userdata);
  write_doubles(out, "sensordata", s.sensordata);
  out.i64("episode_step", s.episode_step);
  out.u32("episode_over", s.episode_over ? 1 : 0);
}

SimState read_sim_state(nn::BinaryReader& in, const std::string& path) {
  SimState s;
  s.task = in.text("task");
  s.time = in.f64("time");
  s.qpos = read_doubles(in, "qpos", path);
  s.qvel = read_doubles(in, "qvel", path);
  s.act = read_doubles(in, "act", path);
  s.ctrl = read_doubles(in, "ctrl", path);
  s.qacc_warmstart = read_doubles(in, "qacc_warmstart", path);
  s.qfrc_applied = read_doubles(in, "qfrc_applied", path);
  s.xfrc_applied = read_doubles(in, "xfrc_applied", path);
  s.mocap_pos = read_doubles(in, "mocap_pos", path);
  s.mocap_quat = read_doubles(in, "mocap_quat", path);
  s.userdata = read_doubles(in, "userdata", path);
  s.sensordata = read_doubles(in, "sensordata", path);
  s.episode_step = static_cast<int>(in.i64("episode_step"));
  s.episode_over = in.u32("episode_over") != 0;
  return s;
}

std::string Experiment::checkpoint_location(const std::string& folder) {
  if (fs::exists(fs::path(folder) / kManifest)) return folder;
  const std::string old = folder + ".old";
  if (fs::exists(fs::path(old) / kManifest)) return old;
  throw std::runtime_error(str("no checkpoint in ", folder, " (", kManifest,
                               " missing: the run never saved one, ", "or the folder is not a checkpoint)"));
}

std::string Experiment::learner_state_location(const std::string& run_folder) {
  const std::string checkpoint = checkpoint_location(run_folder + "/checkpoint");
  if (fs::exists(fs::path(checkpoint) / "labelled_pairs.ckpt")) return checkpoint;
  const std::string graph = run_folder + "/reward_node";
  if (fs::exists(fs::path(graph) / "labelled_pairs.ckpt")) return graph;
  return "";
}

void Experiment::save_checkpoint(const std::string& folder, const std::string& note) const {
  require(!folder.empty(), "save_checkpoint: empty folder");
  // Always written aside and swapped in, so a crash mid-save leaves the last complete checkpoint (a learner in
  // another process, the ROS reward node, keeps its own state in <run>/reward_node/).
  const std::string tmp = folder + ".tmp", old = folder + ".old";
  // After a save killed between its renames, `old` holds the only complete checkpoint: put it back first, so
  // that the sequence below never deletes the last complete one.
  if (!fs::exists(fs::path(folder) / kManifest) && fs::exists(fs::path(old) / kManifest)) {
    fs::remove_all(folder);
    fs::rename(old, folder);
  }
  fs::remove_all(tmp);
  fs::create_directories(tmp);
  const std::string prefix = tmp + "/";
  if (pixel_) {
    pixel_->save(prefix);  // agent.ckpt, replay.ckpt, pixel.ckpt
  } else {
    agent_->save(prefix + "agent.ckpt");
    replay_->save(prefix + "replay.ckpt");
  }
  if (learner_) learner_->save(prefix);
  if (behaviour_) behaviour_->save(prefix + "behaviour.ckpt");
  if (checkpoint_extra_) checkpoint_extra_(tmp);
  const auto files = checkpoint_files(tmp);

  nn::BinaryWriter out;
  out.text("config", config_.to_yaml());
  out.i64("step", step_);
  out.i64("interact_count", interact_count_);
  out.i64("episode", episode_);
  out.i64("eval_round", eval_round_);
  out.u32("done", done_ ? 1 : 0);
  out.floats("obs", obs_.data(), static_cast<uint64_t>(obs_.size()));
  out.i64("current.step", current_.step);
  out.i64("current.episode", current_.episode);
  out.f64("current.true_return", current_.true_return);
  out.f64("current.model_return", current_.model_return);
  out.u32("current.success", current_.success ? 1 : 0);
  out.u32("current.diverged", current_.diverged ? 1 : 0);
  write_doubles(out, "recent_true_returns", {recent_true_returns_.begin(), recent_true_returns_.end()});
  std::ostringstream rng_state;
  Rng copy = rng_;  // engine() is non-const; streaming a copy writes the same state
  rng_state << copy.engine();
  out.text("rng", rng_state.str());
  out.f64("wall_seconds", wall_seconds());
  const bool started = step_ > 0;  // the training task has no state before its first reset
  out.u32("has_task_state", started ? 1 : 0);
  if (started) write_sim_state(out, pixel_ ? pixel_->env().task().save_state() : task_->save_state());
  out.u32("has_entropy", entropy_->reward ? 1 : 0);
  if (entropy_->reward) entropy_->reward->write(out);
  out.u32("has_learner", learner_ ? 1 : 0);
  out.u64("files", files.size());
  for (const auto& [name, size] : files) {
    out.text("file", name);
    out.u64("size", size);
  }
  out.text("note", note);
  out.save(prefix + kManifest, "experiment", kExperimentStateVersion);

  // Swap: a kill between the two renames leaves the previous checkpoint as `old` (checkpoint_location).
  fs::remove_all(old);
  if (fs::exists(folder)) fs::rename(folder, old);
  fs::rename(tmp, folder);
  fs::remove_all(old);
}

void Experiment::load_checkpoint(const std::string& requested) {
  require(step_ == 0 && episode_ == 0, "load_checkpoint: only on a freshly constructed experiment");
  const std::string folder = checkpoint_location(requested);
  const std::string path = folder + "/" + kManifest;
  nn::BinaryReader in(path, "experiment", kExperimentStateVersion);
  // The saved text is read back as a configuration first, so a checkpoint written before a key existed (read
  // with its legacy value, experiment_config.cpp) still matches the same run's configuration.
  std::string saved_config = in.text("config");
  try {
    ExperimentConfig saved = parse_resolved_config_text(saved_config, "the checkpoint's configuration");
    saved_config = saved.to_yaml();
  } catch (const std::exception&) {
    // unreadable as a configuration: compared as text, which names the first difference
  }
  const std::string current_config = config_.to_yaml();
  if (saved_config != current_config)
    throw std::runtime_error(str("checkpoint ", folder, " belongs to another configuration: ",
                                 first_difference(saved_config, current_config)));
  const int64_t step = in.i64("step"), interact_count = in.i64("interact_count");
  const int64_t episode = in.i64("episode"), eval_round = in.i64("eval_round");
  const bool done = in.u32("done") != 0;
  const std::vector<float> obs = in.floats("obs");
  EpisodeSummary current;
  current.step = in.i64("current.step");
  current.episode = static_cast<int>(in.i64("current.episode"));
  current.true_return = in.f64("current.true_return");
  current.model_return = in.f64("current.model_return");
  current.success = in.u32("current.success") != 0;
  current.diverged = in.u32("current.diverged") != 0;
  const std::vector<double> recent = read_doubles(in, "recent_true_returns", path);
  std::istringstream rng_state(in.text("rng"));
  std::mt19937_64 engine;
  rng_state >> engine;
  if (rng_state.fail()) throw std::runtime_error(str("checkpoint '", path, "': unreadable RNG state"));
  const double wall = in.f64("wall_seconds");
  const bool has_task_state = in.u32("has_task_state") != 0;
  SimState task_state;
  if (has_task_state) task_state = read_sim_state(in, path);
  const bool has_entropy = in.u32("has_entropy") != 0;
  require(has_entropy == (entropy_->reward != nullptr),
          str("checkpoint '", path, "': state-entropy statistics ", has_entropy ? "present" : "missing"));
  if (has_entropy) entropy_->reward->read(in);
  const bool has_learner = in.u32("has_learner") != 0;
  require(has_learner == (learner_ != nullptr),
          str("checkpoint '", path, "': reward learner ", has_learner ? "present" : "missing"));
  std::vector<std::pair<std::string, uint64_t>> listed(in.u64("files"));
  for (auto& [name, size] : listed) {
    name = in.text("file");
    size = in.u64("size");
  }
  loaded_note_ = in.text("note");
  in.expect_end();
  if (step < 0 || step > config_.steps || episode < 0 || eval_round < 0 || interact_count < 0 ||
      (step > 0) != has_task_state || (step > 0 && obs.size() != static_cast<size_t>(task_spec().obs_dim)))
    throw std::runtime_error(str("checkpoint '", path, "': inconsistent counters or observation"));
  for (const auto& [name, size] : listed) {
    const fs::path file = fs::path(folder) / name;
    if (!fs::exists(file) || fs::file_size(file) != size)
      throw std::runtime_error(str("checkpoint ", folder, ": ", name, " is missing or not the file ",
                                   kManifest, " lists (", size, " bytes)"));
  }

  if (pixel_) {
    pixel_->load(folder + "/");  // also restores the rendered task and its frame stack
    const auto& replay = pixel_->replay();
    require(step > replay.capacity() ? replay.size() <= replay.capacity() : replay.size() == step,
            str("checkpoint ", folder, ": frame replay holds ", replay.size(), " transitions at step ", step));
  } else {
    agent_->load(folder + "/agent.ckpt");
    replay_->load(folder + "/replay.ckpt");
    require(
        replay_->size() == std::min(step, replay_->capacity()),
        str("checkpoint ", folder, ": replay buffer holds ", replay_->size(), " transitions at step ", step));
  }
  if (learner_) learner_->load(folder + "/");
  if (behaviour_) {
    behaviour_->load(folder + "/behaviour.ckpt");
    refresh_behaviour();
  }
  if (has_task_state && !pixel_) task_->restore_state(task_state);

  rng_.engine() = engine;
  step_ = step;
  interact_count_ = interact_count;
  episode_ = static_cast<int>(episode);
  eval_round_ = static_cast<int>(eval_round);
  done_ = step > 0 ? done : true;
  obs_ = Eigen::Map<const Eigen::VectorXf>(obs.data(), static_cast<Eigen::Index>(obs.size()));
  current_ = current;
  recent_true_returns_.assign(recent.begin(), recent.end());
  start_time_ -= wall;  // wall_seconds() continues from the checkpoint's
}

}  // namespace surf
