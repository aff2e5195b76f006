// write_dataset_h5: recorded runs -> the HDF5 layout of dataset_h5.h (docs/datasets.md).
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <stdexcept>

#include "dataset_h5.h"
#include "h5_io.h"
#include "surf/common/check.h"
#include "surf/tasks/task.h"
#include "surf/teacher/preference.h"
#include "surf_reward/message_conversion.h"

namespace surf_reward {
namespace {

using namespace dataset_h5;
using surf::str;
using Clock = std::chrono::steady_clock;
namespace fs = std::filesystem;

[[noreturn]] void fail(const std::string& message) { throw std::runtime_error(message); }

// A rebuilt episode and its place in the file.
struct EpisodeRef {
  int run = 0;
  int64_t index = 0;  // episode_<index>
  const RecordedEpisode* episode = nullptr;
};

std::string teacher_kind_name(uint8_t kind) {
  switch (kind) {
    case surf_msgs::PreferenceLabel::TEACHER_SCRIPTED: return "scripted";
    case surf_msgs::PreferenceLabel::TEACHER_HUMAN: return "human";
    case surf_msgs::PreferenceLabel::TEACHER_EXTERNAL: return "external";
  }
  return "unknown";
}

// The segment must be steps [start, start + steps) of a complete recorded episode, value for value, because
// the file stores it as that reference only.
void check_segment(const surf_msgs::Segment& s, const char* which, const QueryRecord& q,
                   const std::map<uint32_t, EpisodeRef>& episodes) {
  const auto id = q.query.query_id;
  const auto it = episodes.find(s.episode);
  if (it == episodes.end())
    fail(str("query ", id, " (", q.source, "): its ", which, " segment is in episode ", s.episode,
             ", which is not a complete episode on ", "/surf/transitions",
             " in the bags (the dataset stores segments as episode + start + length): add the bags that "
             "hold that episode"));
  const auto& steps = it->second.episode->steps;
  if (s.start_step + uint64_t(s.steps) > steps.size())
    fail(str("query ", id, " (", q.source, "): its ", which, " segment, steps ", s.start_step, "+", s.steps,
             ", runs past the end of episode ", s.episode, " (", steps.size(), " steps)"));
  const size_t od = s.obs_dim, ad = s.action_dim;
  for (uint32_t t = 0; t < s.steps; ++t) {
    const StepRecord& r = *steps[s.start_step + t];
    const bool same =
        r.obs.size() == od && r.action.size() == ad && s.obs.size() >= (t + 1) * od &&
        s.action.size() >= (t + 1) * ad && std::equal(r.obs.begin(), r.obs.end(), s.obs.begin() + t * od) &&
        std::equal(r.action.begin(), r.action.end(), s.action.begin() + t * ad) &&
        (s.true_reward.empty() || s.true_reward.at(t) == static_cast<float>(r.true_reward));
    if (!same)
      fail(str("query ", id, " (", q.source, "): its ", which, " segment differs from episode ", s.episode,
               " at step ", s.start_step + t, ": the queries' episode numbers do not match the transitions'"));
  }
}

class WriteProgress {
 public:
  WriteProgress(const DatasetExportOptions& o, int64_t total) : o_(o), total_(total) {}
  void update(int64_t done) {
    const auto now = Clock::now();
    if (!o_.progress || std::chrono::duration<double>(now - last_).count() < o_.progress_every_s) return;
    last_ = now;
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    std::fprintf(stderr, "%s: writing episodes: %lld/%lld steps (%.0f%%), %.0f s, ETA %.0f s\n",
                 o_.tool.c_str(), static_cast<long long>(done), static_cast<long long>(total_),
                 total_ > 0 ? 100.0 * double(done) / double(total_) : 100.0, elapsed,
                 done > 0 ? elapsed * double(total_ - done) / double(done) : 0.0);
  }

 private:
  const DatasetExportOptions& o_;
  int64_t total_;
  Clock::time_point start_ = Clock::now(), last_ = Clock::now();
};

// The `states` group of an episode; false (nothing written) when some step carries no state.
bool write_states(const h5::Node& episode, const RecordedEpisode& e) {
  for (const StepRecord* s : e.steps)
    if (s->state.task.empty()) return false;
  const hsize_t T = e.steps.size();
  const h5::Node g = episode.create_group(kStates);
  std::vector<double> time;
  std::vector<uint32_t> episode_step;
  std::vector<uint8_t> episode_over;
  for (const StepRecord* s : e.steps) {
    time.push_back(s->state.time);
    episode_step.push_back(s->state.episode_step);
    episode_over.push_back(s->state.episode_over ? 1 : 0);
  }
  g.dataset("time", {T}, time);
  g.dataset("episode_step", {T}, episode_step);
  g.dataset("episode_over", {T}, episode_over);
  for (const StateField& f : state_fields()) {
    const size_t width = (e.steps.front()->state.*f.member).size();
    std::vector<double> values;
    values.reserve(T * width);
    for (const StepRecord* s : e.steps) {
      const auto& v = s->state.*f.member;
      if (v.size() != width)
        fail(str("episode ", e.number, ": simulator state field ", f.name, " changes length (", width, " then ",
                 v.size(), ")"));
      values.insert(values.end(), v.begin(), v.end());
    }
    g.dataset(f.name, {T, hsize_t(width)}, values);
  }
  return true;
}

void write_episode(const h5::Node& parent, const EpisodeRef& ref, bool states, DatasetExportSummary& summary) {
  const RecordedEpisode& e = *ref.episode;
  const h5::Node g = parent.create_group(episode_group(ref.index));
  const hsize_t T = e.steps.size(), od = e.steps.front()->obs.size(), ad = e.steps.front()->action.size();
  g.attribute("id", ref.index);
  g.attribute("run", int64_t(ref.run));
  g.attribute("run_episode", int64_t(e.number));
  g.attribute("first_step", int64_t(e.first_step));
  g.attribute("total_steps", int64_t(T));
  std::vector<float> obs, action, model_reward;
  std::vector<double> reward;
  std::vector<uint8_t> terminations, truncations, success, time_limit;
  obs.reserve((T + 1) * od);
  action.reserve(T * ad);
  for (hsize_t t = 0; t < T; ++t) {
    const StepRecord& s = *e.steps[t];
    if (t + 1 < T && s.next_obs != e.steps[t + 1]->obs)
      fail(str("episode ", e.number, " step ", t, ": next_obs differs from the next step's obs"));
    obs.insert(obs.end(), s.obs.begin(), s.obs.end());
    action.insert(action.end(), s.action.begin(), s.action.end());
    reward.push_back(s.true_reward);
    model_reward.push_back(s.model_reward);
    terminations.push_back(0);  // the tasks have no terminal states: every end is a truncation
    truncations.push_back(s.done ? 1 : 0);
    success.push_back(s.success ? 1 : 0);
    time_limit.push_back(s.time_limit ? 1 : 0);
  }
  const auto& last = e.steps.back()->next_obs;
  obs.insert(obs.end(), last.begin(), last.end());
  g.dataset("observations", {T + 1, od}, obs);
  g.dataset("actions", {T, ad}, action);
  g.dataset("rewards", {T}, reward);
  g.dataset("terminations", {T}, terminations);
  g.dataset("truncations", {T}, truncations);
  const h5::Node infos = g.create_group(kInfos);
  infos.dataset("success", {T}, success);
  infos.dataset("time_limit", {T}, time_limit);
  infos.dataset("model_reward", {T}, model_reward);
  if (states && !write_states(g, e)) ++summary.episodes_without_states;
}

void write_file(const RecordedRuns& recorded, const std::string& path, const DatasetExportOptions& options,
                DatasetExportSummary& summary) {
  const auto& runs = recorded.runs;
  // Episodes of every run, numbered across the file; queries checked against them.
  std::vector<std::vector<RecordedEpisode>> run_episodes;
  std::vector<std::map<uint32_t, EpisodeRef>> by_number(runs.size());
  std::vector<EpisodeRef> all;
  for (size_t r = 0; r < runs.size(); ++r) {
    run_episodes.push_back(rebuild_episodes(runs[r], summary.incomplete_episodes));
  }
  for (size_t r = 0; r < runs.size(); ++r)
    for (const auto& e : run_episodes[r]) {
      EpisodeRef ref{int(r), int64_t(all.size()), &e};
      all.push_back(ref);
      by_number[r][e.number] = ref;
      summary.steps += int64_t(e.steps.size());
    }
  for (size_t r = 0; r < runs.size(); ++r) {
    for (const auto& [id, q] : runs[r].queries) {
      check_segment(q.query.first, "first", q, by_number[r]);
      check_segment(q.query.second, "second", q, by_number[r]);
    }
    for (const auto& [id, l] : runs[r].labels)
      if (!runs[r].queries.count(id))
        fail(str("label of query ", id, " (", l.source, "): no such query in the run's bags"));
  }

  const h5::Node file = h5::create_file(path);
  const auto& first = runs.front();
  file.attribute("format", std::string(kDatasetFormat));
  file.attribute("layout_version", kDatasetLayoutVersion);
  file.attribute("task", first.config.task);
  const auto spec = surf::make_task(first.config.task)->spec();
  file.attribute("obs_dim", int64_t(spec.obs_dim));
  file.attribute("action_dim", int64_t(spec.action_dim));
  file.attribute("config", first.config_text);
  file.attribute("commit", first.commit.empty() ? std::string("unknown") : first.commit);
  file.attribute("created_by", options.tool);
  file.attribute("num_runs", int64_t(runs.size()));
  file.attribute("total_episodes", int64_t(all.size()));
  file.attribute("total_steps", summary.steps);
  file.attribute("has_states", int64_t(options.states ? 1 : 0));

  const h5::Node runs_group = file.create_group(kRuns);
  for (size_t r = 0; r < runs.size(); ++r) {
    const h5::Node g = runs_group.create_group(run_group(int(r)));
    g.attribute("config", runs[r].config_text);
    g.attribute("commit", runs[r].commit);
    g.attribute("run_folder", runs[r].run_folder);
    g.attribute("method", runs[r].config.method);
    g.attribute("seed", int64_t(runs[r].config.seed));
    std::string sources;
    for (const auto& s : runs[r].sources) sources += (sources.empty() ? "" : "\n") + s;
    g.attribute("sources", sources);
    g.attribute("duplicate_labels", int64_t(runs[r].duplicate_labels));
    g.attribute("transitions", int64_t(runs[r].steps.size()));
  }

  const h5::Node episodes = file.create_group(kEpisodes);
  WriteProgress progress(options, summary.steps);
  int64_t written = 0;
  for (const auto& ref : all) {
    write_episode(episodes, ref, options.states, summary);
    written += int64_t(ref.episode->steps.size());
    progress.update(written);
  }
  summary.episodes = int(all.size());

  // Queries and labels, in (run, query id) order; a label's row points at its query's row.
  std::vector<int32_t> q_run, l_run;
  std::vector<uint64_t> q_id, l_id;
  std::vector<uint32_t> q_round, first_start, second_start, length, window_start, window_steps, l_round;
  std::vector<int64_t> first_episode, second_episode, query_index;
  std::vector<int8_t> label;
  std::vector<uint8_t> teacher_kind;
  std::vector<std::string> choice, kind_name, teacher_id;
  std::vector<double> shown, answered;
  for (size_t r = 0; r < runs.size(); ++r)
    for (const auto& [id, rec] : runs[r].queries) {
      const auto& q = rec.query;
      const auto found = runs[r].labels.find(id);
      if (found != runs[r].labels.end()) {
        const auto& l = found->second.label;
        const auto p = from_choice(l.choice);
        query_index.push_back(int64_t(q_id.size()));
        l_run.push_back(int32_t(r));
        l_id.push_back(id);
        l_round.push_back(l.feedback_round);
        label.push_back(p == surf::teacher::Preference::kSkip ? kSkipLabel
                                                              : int8_t(surf::teacher::label_value(p)));
        choice.push_back(surf::teacher::to_string(p));
        teacher_kind.push_back(l.teacher_kind);
        kind_name.push_back(teacher_kind_name(l.teacher_kind));
        teacher_id.push_back(l.teacher_id);
        shown.push_back(l.shown_stamp.toSec());
        answered.push_back(l.answered_stamp.toSec());
      }
      q_run.push_back(int32_t(r));
      q_id.push_back(id);
      q_round.push_back(q.feedback_round);
      first_episode.push_back(by_number[r].at(q.first.episode).index);
      first_start.push_back(q.first.start_step);
      second_episode.push_back(by_number[r].at(q.second.episode).index);
      second_start.push_back(q.second.start_step);
      length.push_back(q.first.steps);
      window_start.push_back(q.label_window_start);
      window_steps.push_back(q.label_window_steps);
    }
  const hsize_t nq = q_id.size(), nl = l_id.size();
  const h5::Node queries = file.create_group(kQueries);
  queries.dataset("run", {nq}, q_run);
  queries.dataset("query_id", {nq}, q_id);
  queries.dataset("round", {nq}, q_round);
  queries.dataset("first_episode", {nq}, first_episode);
  queries.dataset("first_start", {nq}, first_start);
  queries.dataset("second_episode", {nq}, second_episode);
  queries.dataset("second_start", {nq}, second_start);
  queries.dataset("length", {nq}, length);
  queries.dataset("label_window_start", {nq}, window_start);
  queries.dataset("label_window_steps", {nq}, window_steps);
  const h5::Node labels = file.create_group(kLabels);
  labels.dataset("query_index", {nl}, query_index);
  labels.dataset("run", {nl}, l_run);
  labels.dataset("query_id", {nl}, l_id);
  labels.dataset("round", {nl}, l_round);
  labels.dataset("label", {nl}, label);
  labels.strings("choice", choice);
  labels.dataset("teacher_kind", {nl}, teacher_kind);
  labels.strings("teacher_kind_name", kind_name);
  labels.strings("teacher_id", teacher_id);
  labels.dataset("shown_time", {nl}, shown);
  labels.dataset("answered_time", {nl}, answered);
  summary.queries = int(nq);
  summary.labels = int(nl);

  std::vector<int32_t> m_run;
  std::vector<uint32_t> version, m_round;
  std::vector<uint64_t> m_step, bytes, hash;
  std::vector<double> stamp;
  std::vector<std::string> format;
  for (size_t r = 0; r < runs.size(); ++r)
    for (const auto& [v, m] : runs[r].reward_models) {
      m_run.push_back(int32_t(r));
      version.push_back(v);
      m_round.push_back(m.feedback_round);
      m_step.push_back(m.step);
      bytes.push_back(m.bytes);
      hash.push_back(m.fnv1a);
      stamp.push_back(m.stamp);
      format.push_back(m.format);
    }
  const hsize_t nm = version.size();
  const h5::Node models = file.create_group(kRewardModels);
  models.dataset("run", {nm}, m_run);
  models.dataset("version", {nm}, version);
  models.dataset("round", {nm}, m_round);
  models.dataset("step", {nm}, m_step);
  models.dataset("bytes", {nm}, bytes);
  models.dataset("fnv1a", {nm}, hash);
  models.dataset("time", {nm}, stamp);
  models.strings("format", format);
  summary.reward_models = int(nm);
  summary.runs = int(runs.size());
  if (H5Fflush(file.id(), H5F_SCOPE_GLOBAL) < 0) fail(str("cannot flush ", path));
}

}  // namespace

DatasetExportSummary write_dataset_h5(const RecordedRuns& recorded, const std::string& path,
                                      const DatasetExportOptions& options) {
  if (recorded.runs.empty()) fail("no recorded run to export");
  const fs::path target(path);
  const fs::path temporary =
      target.parent_path() / str(".", target.filename().string(), ".tmp.", ::getpid());
  DatasetExportSummary summary;
  try {
    write_file(recorded, temporary.string(), options, summary);  // the file is closed when this returns
    fs::rename(temporary, target);
  } catch (...) {
    std::error_code ignored;
    fs::remove(temporary, ignored);
    throw;
  }
  return summary;
}

}  // namespace surf_reward
