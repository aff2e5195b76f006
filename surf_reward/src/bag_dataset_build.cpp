// BagDataset from recorded runs (read from bags or from an exported dataset file): episodes rebuilt from the
// transitions, queries checked and matched with their labels, the labelled pairs as recorded and as judged.
#include <chrono>
#include <iomanip>
#include <map>
#include <sstream>
#include <stdexcept>

#include "bag_dataset.h"
#include "surf/common/check.h"
#include "surf/tasks/task.h"
#include "surf_reward/message_conversion.h"

namespace surf_reward {
namespace {

using surf::str;
using surf::teacher::Preference;

[[noreturn]] void fail(const std::string& message) { throw std::runtime_error(message); }

// "key: value" of a metadata line at the top of the /surf/config text ("" when absent).
std::string metadata(const std::string& text, const std::string& key) {
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line))
    if (line.rfind(key + ": ", 0) == 0) return line.substr(key.size() + 2);
  return "";
}

// Human-teacher queries carry no true rewards: take them from the rebuilt episode, else zeros (diagnostics
// only).
bool fill_true_rewards(surf_msgs::Segment& segment, const std::map<uint32_t, const RecordedEpisode*>& episodes) {
  if (!segment.true_reward.empty()) return true;
  segment.true_reward.assign(segment.steps, 0.0f);
  const auto it = episodes.find(segment.episode);
  if (it == episodes.end() || segment.start_step + segment.steps > it->second->steps.size()) return false;
  for (uint32_t t = 0; t < segment.steps; ++t)
    segment.true_reward[t] = static_cast<float>(it->second->steps[segment.start_step + t]->true_reward);
  return true;
}

// Steps [start, start + steps) of a checked segment.
surf_msgs::Segment judged_window(const surf_msgs::Segment& s, uint32_t start, uint32_t steps) {
  surf_msgs::Segment w = s;
  w.start_step += start;
  w.steps = steps;
  w.obs.assign(s.obs.begin() + start * s.obs_dim, s.obs.begin() + (start + steps) * s.obs_dim);
  w.action.assign(s.action.begin() + start * s.action_dim, s.action.begin() + (start + steps) * s.action_dim);
  w.true_reward.assign(s.true_reward.begin() + start, s.true_reward.begin() + start + steps);
  if (s.states.size() == s.steps) w.states.assign(s.states.begin() + start, s.states.begin() + start + steps);
  return w;
}

// Labels of query ids no bag of the run holds are an error that lists them.
void check_label_ids(const RecordedRun& run) {
  std::vector<uint64_t> unknown;
  for (const auto& [id, label] : run.labels)
    if (!run.queries.count(id)) unknown.push_back(id);
  if (unknown.empty()) return;
  std::string ids;
  for (size_t i = 0; i < unknown.size() && i < 10; ++i) ids += str(i ? ", " : "", unknown[i]);
  if (unknown.size() > 10) ids += str(", ... (", unknown.size(), " in all)");
  fail(str("labels for queries that are not in the bags: ids ", ids, " (run of ", run.source_list(),
           "): record ", kQueriesTopic, " from the start of the run, or add the bag that has them"));
}

// Every query of a run in id order, true rewards filled in where a human teacher left them out, checked
// (sizes, NaN, one shape). `without_true_rewards` counts those whose episode is not in the bags either.
std::vector<surf_msgs::SegmentPairQuery> checked_queries(const RecordedRun& run,
                                                         const std::vector<RecordedEpisode>& episodes,
                                                         int& without_true_rewards) {
  std::map<uint32_t, const RecordedEpisode*> by_number;
  for (const auto& e : episodes) by_number[e.number] = &e;
  std::vector<surf_msgs::SegmentPairQuery> all;
  for (const auto& [id, entry] : run.queries) {
    all.push_back(entry.query);
    const bool known_first = fill_true_rewards(all.back().first, by_number);
    const bool known_second = fill_true_rewards(all.back().second, by_number);
    if (!known_first || !known_second) ++without_true_rewards;
  }
  if (all.empty()) return all;
  try {
    from_query_msgs(all);
  } catch (const std::exception& e) {
    fail(str("run of ", run.source_list(), ": ", e.what()));
  }
  return all;
}

// The labelled queries as recorded and as judged (their label windows), with one label window length.
struct LabelledQueries {
  std::vector<surf_msgs::SegmentPairQuery> whole, judged;
  std::vector<Preference> preferences;
  std::vector<uint64_t> ids;
  int window_start = 0, window_steps = 0;
  bool one_shape = true;  // false e.g. for PEBBLE (50 steps) and SURF (60) runs together: judged windows only

  void add(const surf_msgs::SegmentPairQuery& q, Preference p, const std::string& bag) {
    const int start = static_cast<int>(q.label_window_start), steps = static_cast<int>(q.label_window_steps);
    if (steps <= 0 || start + steps > int(q.first.steps))
      fail(str("query ", q.query_id, " (", bag, "): label window ", start, "+", steps, " outside its ",
               q.first.steps, "-step segments"));
    if (whole.empty()) {
      window_start = start;
      window_steps = steps;
    } else if (steps != window_steps) {
      fail(str("query ", q.query_id, " (", bag, ") was judged on ", steps, " steps, earlier queries on ",
               window_steps, ": labels of different window lengths cannot be combined"));
    } else if (start != window_start || q.first.steps != whole.front().first.steps) {
      one_shape = false;
    }
    whole.push_back(q);
    judged.push_back(q);
    judged.back().first = judged_window(q.first, start, steps);
    judged.back().second = judged_window(q.second, start, steps);
    preferences.push_back(p);
    ids.push_back(q.query_id);
  }
};

}  // namespace

RecordedRun RecordedRun::from_config_text(const std::string& text, const std::string& source) {
  RecordedRun run;
  run.config_text = text;
  run.commit = metadata(text, "commit");
  run.run_folder = metadata(text, "run_folder");
  try {
    run.config = surf::parse_resolved_config_text(text, str(kConfigTopic, " of ", source));
  } catch (const std::exception& e) {
    fail(str("bag ", source, ": ", e.what()));
  }
  run.sources.push_back(source);
  return run;
}

std::string RecordedRun::source_list() const {
  std::string s;
  for (const auto& b : sources) s += (s.empty() ? "" : ", ") + b;
  return s;
}

std::vector<RecordedEpisode> rebuild_episodes(const RecordedRun& run, int& incomplete) {
  std::vector<RecordedEpisode> complete;
  RecordedEpisode current;
  bool valid = false;
  uint64_t previous_step = 0;
  for (const auto& [step, s] : run.steps) {
    const bool continues = valid && s.episode == current.number && s.episode_step == current.steps.size() &&
                           step == previous_step + 1;
    if (!continues) {
      if (!current.steps.empty()) ++incomplete;  // ended without done, or a gap
      current = RecordedEpisode{s.episode, step, {}};
      valid = s.episode_step == 0;
    }
    previous_step = step;
    current.steps.push_back(&s);
    if (s.done) {
      if (valid)
        complete.push_back(std::move(current));
      else
        ++incomplete;
      current = RecordedEpisode{};
      valid = false;
    }
  }
  if (!current.steps.empty()) ++incomplete;  // the episode in progress when recording stopped
  return complete;
}

BagDataset::BagDataset(int obs_dim, int action_dim, int max_episodes)
    : obs_dim_(obs_dim), action_dim_(action_dim), episodes_(obs_dim, action_dim, max_episodes) {}

BagDataset BagDataset::from_runs(const RecordedRuns& recorded) {
  const std::vector<RecordedRun>& runs = recorded.runs;
  if (runs.empty()) fail("no recorded run");
  const auto start = std::chrono::steady_clock::now();
  const auto spec = surf::make_task(runs.front().config.task)->spec();
  const int obs_dim = spec.obs_dim, action_dim = spec.action_dim;
  BagDatasetCounts counts;
  counts.messages = recorded.messages;
  counts.bags = recorded.sources;
  counts.runs = static_cast<int>(runs.size());

  // Episodes first: human-teacher queries take their true rewards from them.
  std::vector<std::vector<RecordedEpisode>> run_episodes;
  int total_episodes = 0;
  for (const auto& run : runs) {
    run_episodes.push_back(rebuild_episodes(run, counts.incomplete_episodes));
    total_episodes += static_cast<int>(run_episodes.back().size());
    counts.transitions += static_cast<int64_t>(run.steps.size());
  }
  BagDataset data(obs_dim, action_dim, std::max(1, total_episodes));
  data.config_ = runs.front().config;
  data.commit_ = runs.front().commit;
  for (size_t r = 0; r < runs.size(); ++r)
    for (const auto& episode : run_episodes[r])
      for (const StepRecord* s : episode.steps)
        data.episodes_.add(Eigen::Map<const Eigen::VectorXf>(s->obs.data(), obs_dim),
                           Eigen::Map<const Eigen::VectorXf>(s->action.data(), action_dim),
                           static_cast<float>(s->true_reward), s == episode.steps.back());
  counts.episodes = total_episodes;

  size_t total_queries = 0;
  for (const auto& run : runs) total_queries += run.queries.size();
  if (total_queries == 0)
    fail(str("no ", kQueriesTopic, " messages in ", runs.front().source_list(), ": nothing to train on"));
  LabelledQueries labelled;
  for (size_t r = 0; r < runs.size(); ++r) {
    const RecordedRun& run = runs[r];
    check_label_ids(run);
    const auto queries = checked_queries(run, run_episodes[r], counts.queries_without_true_rewards);
    counts.queries += static_cast<int>(run.queries.size());
    counts.labels += static_cast<int>(run.labels.size());
    counts.duplicate_labels += run.duplicate_labels;
    counts.unanswered_queries += static_cast<int>(run.queries.size() - run.labels.size());
    for (const auto& q : queries) {
      const auto label = run.labels.find(q.query_id);
      if (label == run.labels.end()) continue;
      const Preference p = from_choice(label->second.label.choice);
      if (p == Preference::kSkip)
        ++counts.skipped;
      else
        labelled.add(q, p, run.queries.at(q.query_id).source);
    }
  }
  if (counts.labels == 0)
    fail(str("no ", kLabelsTopic, " messages in ", runs.front().source_list(), ": no labels"));
  if (labelled.whole.empty()) fail(str("all ", counts.labels, " labels are SKIP: nothing to train on"));
  data.judged_pairs_ = from_query_msgs(labelled.judged);
  data.whole_segments_ = labelled.one_shape;
  if (data.whole_segments_) data.pairs_ = from_query_msgs(labelled.whole);
  data.preferences_ = std::move(labelled.preferences);
  data.query_ids_ = std::move(labelled.ids);
  data.label_window_start_ = labelled.window_start;
  data.label_window_steps_ = labelled.window_steps;
  data.counts_ = counts;
  data.bag_lines_ = recorded.lines;
  data.source_kind_ = recorded.source_kind;
  data.read_seconds_ =
      recorded.read_seconds + std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return data;
}

std::string BagDataset::summary() const {
  std::ostringstream out;
  out << "read " << counts_.bags << " " << source_kind_ << "(s) in " << std::fixed << std::setprecision(1) << read_seconds_
      << " s, " << counts_.runs << " run(s), task " << task() << " (obs " << obs_dim_ << ", action "
      << action_dim_ << "), commit " << (commit_.empty() ? "?" : commit_) << ":\n";
  for (const auto& line : bag_lines_) out << line << "\n";
  out << "  queries " << counts_.queries << ", labels " << counts_.labels << " (" << counts_.skipped
      << " SKIP dropped, " << counts_.duplicate_labels << " repeated ignored), unanswered queries "
      << counts_.unanswered_queries << ", labelled pairs " << judged_pairs_.size();
  if (whole_segments_)
    out << " of " << pairs_.length << " steps (judged on steps " << label_window_start_ << "+"
        << label_window_steps_ << ")\n";
  else
    out << " (segments of several shapes; judged windows of " << label_window_steps_ << " steps)\n";
  if (counts_.queries_without_true_rewards > 0)
    out << "  queries without true rewards (not from their episodes either): "
        << counts_.queries_without_true_rewards << "\n";
  out << "  transitions " << counts_.transitions << ", complete episodes " << counts_.episodes
      << ", incomplete episodes dropped " << counts_.incomplete_episodes << "\n";
  return out.str();
}

}  // namespace surf_reward
