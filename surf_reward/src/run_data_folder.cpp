// read_run_data_folder: <run>/data/ -> RecordedRuns (see run_data_folder.h).
#include "run_data_folder.h"

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <stdexcept>

#include "surf/common/check.h"
#include "surf/loop/run_data_log.h"
#include "surf/tasks/task.h"
#include "surf_reward/message_conversion.h"
#include "surf_sim/sim_state_conversion.h"

namespace surf_reward {
namespace {

using surf::str;
namespace fs = std::filesystem;

[[noreturn]] void fail(const std::string& message) { throw std::runtime_error(message); }

StepRecord to_step(const surf::LoggedTransition& t, bool keep_state) {
  StepRecord s;
  s.episode = uint32_t(t.episode);
  s.episode_step = uint32_t(t.episode_step);
  s.obs = t.obs;
  s.action = t.action;
  s.next_obs = t.next_obs;
  s.true_reward = t.true_reward;
  s.model_reward = t.model_reward;
  s.success = t.success;
  s.time_limit = t.time_limit;
  s.done = t.done;
  if (keep_state && t.has_state) s.state = surf_sim::to_msg(t.state);
  return s;
}

// Steps [start, start + length) of a logged episode, as the reward node would have sent them.
surf_msgs::Segment segment_of(const std::map<uint32_t, RecordedEpisode>& episodes, int64_t episode, int64_t start,
                              uint32_t length, int obs_dim, int action_dim, uint64_t id, const char* which,
                              const std::string& log) {
  const auto it = episodes.find(uint32_t(episode));
  if (episode > UINT32_MAX || it == episodes.end())
    fail(str("data log ", log, ": query ", id, ": its ", which, " segment is in episode ", episode,
             ", which is not a complete episode of the log"));
  const auto& steps = it->second.steps;
  if (uint64_t(start) + length > steps.size())
    fail(str("data log ", log, ": query ", id, ": its ", which, " segment, steps ", start, "+", length,
             ", runs past the end of episode ", episode, " (", steps.size(), " steps)"));
  surf_msgs::Segment s;
  s.episode = uint32_t(episode);
  s.start_step = uint32_t(start);
  s.steps = length;
  s.obs_dim = uint32_t(obs_dim);
  s.action_dim = uint32_t(action_dim);
  for (uint32_t t = 0; t < length; ++t) {
    const StepRecord& r = *steps[size_t(start) + t];
    s.obs.insert(s.obs.end(), r.obs.begin(), r.obs.end());
    s.action.insert(s.action.end(), r.action.begin(), r.action.end());
    s.true_reward.push_back(static_cast<float>(r.true_reward));
  }
  return s;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  if (!in) fail(str("run data: cannot read ", path));
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

}  // namespace

bool has_run_data_log(const std::string& run_folder) {
  return fs::is_regular_file(fs::path(run_folder) / "data" / surf::kRunDataLogFile);
}

RecordedRuns read_run_data_folder(const std::string& run_folder, const BagDatasetOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const std::string log_path = (fs::path(run_folder) / "data" / surf::kRunDataLogFile).string();
  const std::string config_path = (fs::path(run_folder) / "data" / surf::kRunDataConfigFile).string();
  if (!fs::exists(log_path)) fail(str("run data: ", log_path, " does not exist (not recorded with --record-data)"));
  RecordedRun run = RecordedRun::from_config_text(read_text(config_path), log_path);
  const surf::RunDataLog log = surf::read_run_data_log(log_path, options.keep_states);
  const auto spec = surf::make_task(run.config.task)->spec();
  if (log.obs_dim != spec.obs_dim || log.action_dim != spec.action_dim)
    fail(str("data log ", log_path, ": obs / action dimensions ", log.obs_dim, " / ", log.action_dim, ", but task ",
             run.config.task, " has ", spec.obs_dim, " / ", spec.action_dim));

  for (const auto& t : log.transitions)
    if (!run.steps.emplace(uint64_t(t.step), to_step(t, options.keep_states)).second)
      fail(str("data log ", log_path, ": two transitions of step ", t.step));
  int incomplete = 0;
  std::map<uint32_t, RecordedEpisode> episodes;
  for (auto& e : rebuild_episodes(run, incomplete)) episodes.emplace(e.number, std::move(e));

  for (const auto& q : log.queries) {
    surf_msgs::SegmentPairQuery m;
    m.query_id = q.id;
    m.feedback_round = q.round;
    m.task = run.config.task;
    m.first = segment_of(episodes, q.origin.episode_first, q.origin.start_first, q.length, log.obs_dim,
                         log.action_dim, q.id, "first", log_path);
    m.second = segment_of(episodes, q.origin.episode_second, q.origin.start_second, q.length, log.obs_dim,
                          log.action_dim, q.id, "second", log_path);
    m.label_window_start = q.label_window_start;
    m.label_window_steps = q.label_window_steps;
    if (!run.queries.emplace(q.id, QueryRecord{m, log_path}).second)
      fail(str("data log ", log_path, ": query id ", q.id, " appears twice"));
  }
  for (const auto& a : log.answers) {
    if (!run.queries.count(a.id)) fail(str("data log ", log_path, ": an answer to unknown query ", a.id));
    surf_msgs::PreferenceLabel label;
    label.query_id = a.id;
    label.feedback_round = a.round;
    label.choice = to_choice(a.choice);
    label.teacher_kind = surf_msgs::PreferenceLabel::TEACHER_SCRIPTED;  // the in-process teacher is B-Pref's
    label.teacher_id = a.teacher;
    if (!run.labels.emplace(a.id, LabelRecord{label, log_path}).second)
      fail(str("data log ", log_path, ": query ", a.id, " is answered twice"));
  }
  for (const auto& m : log.models) {
    RewardModelRecord r;
    r.version = m.version;
    r.feedback_round = m.round;
    r.step = uint64_t(m.step);
    r.format = kRewardModelFormat;
    r.bytes = m.bytes;
    r.fnv1a = m.fnv1a;
    if (!run.reward_models.emplace(r.version, r).second)
      fail(str("data log ", log_path, ": reward-model version ", m.version, " appears twice"));
  }

  RecordedRuns out;
  out.runs.push_back(std::move(run));
  out.source_kind = "data log";
  out.sources = 1;
  out.messages = log.records;
  out.lines.push_back(str("  ", log_path, ": ", log.records, " records"));
  out.read_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace surf_reward
