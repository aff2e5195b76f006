#include "bag_dataset.h"

#include <rosbag/bag.h>
#include <rosbag/exceptions.h>
#include <rosbag/view.h>
#include <std_msgs/String.h>
#include <surf_msgs/PreferenceLabel.h>
#include <surf_msgs/QueryRound.h>
#include <surf_msgs/Transition.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <map>
#include <sstream>
#include <stdexcept>

#include "surf/common/check.h"
#include "surf/tasks/task.h"
#include "surf_reward/message_conversion.h"

namespace surf_reward {
namespace {

using surf::str;
using surf::teacher::Preference;
namespace fs = std::filesystem;

struct QueryEntry {
  surf_msgs::SegmentPairQuery query;
  std::string bag;
};
struct LabelEntry {
  uint8_t choice = 0;
  std::string bag;
};
struct StepEntry {
  uint32_t episode = 0, episode_step = 0;
  std::vector<float> obs, action;
  double true_reward = 0;
  bool done = false;
  bool operator==(const StepEntry& o) const {
    return episode == o.episode && episode_step == o.episode_step && obs == o.obs && action == o.action &&
           true_reward == o.true_reward && done == o.done;
  }
};

// One recorded run: every bag whose /surf/config text is the same.
struct RunData {
  std::string config_text, commit, run_folder;
  surf::ExperimentConfig config;
  std::vector<std::string> bags;
  std::map<uint64_t, QueryEntry> queries;
  std::map<uint64_t, LabelEntry> labels;
  std::map<uint64_t, StepEntry> steps;  // by run step
  int duplicate_labels = 0;
  std::string bag_list() const {
    std::string s;
    for (const auto& b : bags) s += (s.empty() ? "" : ", ") + b;
    return s;
  }
};

// A complete episode rebuilt from transitions: its number in the run and its steps.
struct Episode {
  uint32_t number = 0;
  std::vector<const StepEntry*> steps;
};

[[noreturn]] void fail(const std::string& message) { throw std::runtime_error(message); }

// "key: value" of a metadata line at the top of the /surf/config text ("" when absent).
std::string metadata(const std::string& text, const std::string& key) {
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line))
    if (line.rfind(key + ": ", 0) == 0) return line.substr(key.size() + 2);
  return "";
}

bool same_segment(const surf_msgs::Segment& a, const surf_msgs::Segment& b) {
  return a.episode == b.episode && a.start_step == b.start_step && a.steps == b.steps && a.obs == b.obs &&
         a.action == b.action && a.true_reward == b.true_reward;
}

// Rate-limited progress with an ETA on stderr.
class Progress {
 public:
  Progress(const BagDatasetOptions& options, std::string what, uint64_t total)
      : options_(options), what_(std::move(what)), total_(total), start_(Clock::now()), last_(start_) {}
  void update(uint64_t done) {
    if (!options_.progress) return;
    const auto now = Clock::now();
    if (std::chrono::duration<double>(now - last_).count() < options_.progress_every_s) return;
    last_ = now;
    printed_ = true;
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const double eta = done > 0 ? elapsed * double(total_ - done) / double(done) : 0.0;
    std::fprintf(stderr, "train_offline: %s: %llu/%llu messages (%.0f%%), %.0f s, ETA %.0f s\n",
                 what_.c_str(), static_cast<unsigned long long>(done),
                 static_cast<unsigned long long>(total_),
                 total_ > 0 ? 100.0 * double(done) / double(total_) : 100.0, elapsed, eta);
  }
  void finish() {
    if (printed_)
      std::fprintf(stderr, "train_offline: %s: %llu messages in %.0f s\n", what_.c_str(),
                   static_cast<unsigned long long>(total_),
                   std::chrono::duration<double>(Clock::now() - start_).count());
  }

 private:
  using Clock = std::chrono::steady_clock;
  const BagDatasetOptions& options_;
  std::string what_;
  uint64_t total_;
  Clock::time_point start_, last_;
  bool printed_ = false;
};

template <typename Message>
boost::shared_ptr<Message> instantiate(const rosbag::MessageInstance& m, const std::string& bag) {
  auto msg = m.instantiate<Message>();
  if (!msg)
    fail(str("bag ", bag, ": topic ", m.getTopic(), " carries ", m.getDataType(), ", expected ",
             ros::message_traits::DataType<Message>::value()));
  return msg;
}

void open_bag(rosbag::Bag& bag, const std::string& path) {
  if (!fs::exists(path)) fail(str("bag ", path, " does not exist"));
  try {
    bag.open(path, rosbag::bagmode::Read);
  } catch (const rosbag::BagUnindexedException&) {
    fail(str("bag ", path,
             " has no index (a recording that never finished, e.g. a .bag.active left by a killed "
             "recorder). ",
             reindex_hint(path)));
  } catch (const rosbag::BagException& e) {
    fail(str("cannot read bag ", path, " (", e.what(), "): it may be truncated or damaged. ",
             reindex_hint(path)));
  }
}

// The run a bag belongs to (by its /surf/config text), created when new.
RunData& run_of_bag(rosbag::Bag& bag, const std::string& path, std::vector<RunData>& runs) {
  rosbag::View view(bag, rosbag::TopicQuery(kConfigTopic));
  std::string text;
  for (const auto& m : view) {
    const std::string t = instantiate<std_msgs::String>(m, path)->data;
    if (!text.empty() && t != text)
      fail(str("bag ", path, " holds two different ", kConfigTopic, " messages"));
    text = t;
  }
  if (text.empty())
    fail(str("bag ", path, " has no ", kConfigTopic,
             " message (the run's resolved configuration, latched by the "
             "nodes): record that topic with the others"));
  for (auto& run : runs)
    if (run.config_text == text) {
      run.bags.push_back(path);
      return run;
    }
  RunData run;
  run.config_text = text;
  run.commit = metadata(text, "commit");
  run.run_folder = metadata(text, "run_folder");
  try {
    run.config = surf::parse_resolved_config_text(text, str(kConfigTopic, " of ", path));
  } catch (const std::exception& e) {
    fail(str("bag ", path, ": ", e.what()));
  }
  if (!runs.empty() && run.config.task != runs.front().config.task)
    fail(str("bags of different tasks: ", runs.front().bag_list(), " (", runs.front().config.task, ") and ",
             path, " (", run.config.task, "); train each task separately"));
  run.bags.push_back(path);
  runs.push_back(std::move(run));
  return runs.back();
}

void add_queries(const surf_msgs::QueryRound& round, RunData& run, const std::string& bag) {
  for (const auto& q : round.queries) {
    if (q.task != run.config.task)
      fail(str("bag ", bag, ": query ", q.query_id, " is of task '", q.task, "', the run's is ",
               run.config.task));
    auto [it, inserted] = run.queries.emplace(q.query_id, QueryEntry{q, bag});
    if (!inserted &&
        !(same_segment(it->second.query.first, q.first) && same_segment(it->second.query.second, q.second)))
      fail(str("bag ", bag, ": query id ", q.query_id, " appears twice with different segments (also in ",
               it->second.bag, ")"));
  }
}

void add_label(const surf_msgs::PreferenceLabel& label, RunData& run, const std::string& bag) {
  try {
    from_choice(label.choice);
  } catch (const std::exception& e) {
    fail(str("bag ", bag, ": label of query ", label.query_id, ": ", e.what()));
  }
  auto [it, inserted] = run.labels.emplace(label.query_id, LabelEntry{label.choice, bag});
  if (inserted) return;
  if (it->second.choice != label.choice)
    fail(str("bag ", bag, ": query ", label.query_id, " has two different labels (",
             surf::teacher::to_string(from_choice(it->second.choice)), " in ", it->second.bag, ", ",
             surf::teacher::to_string(from_choice(label.choice)), " here)"));
  ++run.duplicate_labels;
}

void add_transition(const surf_msgs::Transition& t, RunData& run, const std::string& bag, int obs_dim,
                    int action_dim) {
  try {
    validate_transition(t, obs_dim, action_dim);
  } catch (const std::exception& e) {
    fail(str("bag ", bag, ": ", e.what()));
  }
  StepEntry s{t.episode, t.episode_step, t.obs, t.action, t.true_reward, t.done != 0};
  const auto it = run.steps.find(t.step);
  if (it == run.steps.end()) {
    run.steps.emplace(t.step, std::move(s));
  } else if (!(it->second == s)) {
    fail(str("bag ", bag, ": two different transitions of step ", t.step));
  }
}

// Reads the contract's topics of one bag into its run. Returns the messages read.
uint64_t read_bag(const std::string& path, std::vector<RunData>& runs, const BagDatasetOptions& options,
                  int& obs_dim, int& action_dim) {
  rosbag::Bag bag;
  open_bag(bag, path);
  uint64_t read = 0;
  try {
    RunData& run = run_of_bag(bag, path, runs);
    if (obs_dim == 0) {
      const auto spec = surf::make_task(run.config.task)->spec();
      obs_dim = spec.obs_dim;
      action_dim = spec.action_dim;
    }
    rosbag::View view(bag, rosbag::TopicQuery({kQueriesTopic, kLabelsTopic, kTransitionsTopic}));
    Progress progress(options, "reading " + path, view.size());
    for (const auto& m : view) {
      const std::string& topic = m.getTopic();
      if (topic == kQueriesTopic) add_queries(*instantiate<surf_msgs::QueryRound>(m, path), run, path);
      if (topic == kLabelsTopic) add_label(*instantiate<surf_msgs::PreferenceLabel>(m, path), run, path);
      if (topic == kTransitionsTopic)
        add_transition(*instantiate<surf_msgs::Transition>(m, path), run, path, obs_dim, action_dim);
      progress.update(++read);
    }
    progress.finish();
  } catch (const rosbag::BagException& e) {
    fail(str("cannot read bag ", path, " after ", read, " messages (", e.what(), "): it may be truncated. ",
             reindex_hint(path)));
  }
  return read + 1;  // + the configuration
}

// The complete episodes of a run: consecutive steps 0 .. T-1 of one episode number, the last one done.
std::vector<Episode> rebuild_episodes(const RunData& run, int& incomplete) {
  std::vector<Episode> complete;
  Episode current;
  bool valid = false;
  uint64_t previous_step = 0;
  for (const auto& [step, s] : run.steps) {
    const bool continues = valid && s.episode == current.number && s.episode_step == current.steps.size() &&
                           step == previous_step + 1;
    if (!continues) {
      if (!current.steps.empty()) ++incomplete;  // ended without done, or a gap
      current = Episode{s.episode, {}};
      valid = s.episode_step == 0;
    }
    previous_step = step;
    current.steps.push_back(&s);
    if (s.done) {
      if (valid)
        complete.push_back(std::move(current));
      else
        ++incomplete;
      current = Episode{};
      valid = false;
    }
  }
  if (!current.steps.empty()) ++incomplete;  // the episode in progress when recording stopped
  return complete;
}

// Human-teacher queries carry no true rewards: take them from the rebuilt episode, else zeros (diagnostics
// only).
bool fill_true_rewards(surf_msgs::Segment& segment, const std::map<uint32_t, const Episode*>& episodes) {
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
void check_label_ids(const RunData& run) {
  std::vector<uint64_t> unknown;
  for (const auto& [id, label] : run.labels)
    if (!run.queries.count(id)) unknown.push_back(id);
  if (unknown.empty()) return;
  std::string ids;
  for (size_t i = 0; i < unknown.size() && i < 10; ++i) ids += str(i ? ", " : "", unknown[i]);
  if (unknown.size() > 10) ids += str(", ... (", unknown.size(), " in all)");
  fail(str("labels for queries that are not in the bags: ids ", ids, " (run of ", run.bag_list(),
           "): record ", kQueriesTopic, " from the start of the run, or add the bag that has them"));
}

// Every query of a run in id order, true rewards filled in where a human teacher left them out, checked
// (sizes, NaN, one shape). `without_true_rewards` counts those whose episode is not in the bags either.
std::vector<surf_msgs::SegmentPairQuery> checked_queries(const RunData& run,
                                                         const std::vector<Episode>& episodes,
                                                         int& without_true_rewards) {
  std::map<uint32_t, const Episode*> by_number;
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
    fail(str("run of ", run.bag_list(), ": ", e.what()));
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

std::string reindex_hint(const std::string& bag) {
  return str("Repair it with `rosbag reindex ", bag, "` (it keeps the original as *.orig.*) and run again");
}

BagDataset::BagDataset(int obs_dim, int action_dim, int max_episodes)
    : obs_dim_(obs_dim), action_dim_(action_dim), episodes_(obs_dim, action_dim, max_episodes) {}

BagDataset BagDataset::read(const std::vector<std::string>& bags, const BagDatasetOptions& options) {
  if (bags.empty()) fail("no bag given");
  const auto start = std::chrono::steady_clock::now();
  std::vector<RunData> runs;
  runs.reserve(bags.size());
  int obs_dim = 0, action_dim = 0;
  BagDatasetCounts counts;
  std::vector<std::string> lines;
  for (const auto& path : bags) {
    const auto before = runs.size();
    const uint64_t messages = read_bag(path, runs, options, obs_dim, action_dim);
    counts.messages += static_cast<int64_t>(messages);
    lines.push_back(str("  ", path, ": ", messages, " messages", runs.size() > before ? " (new run)" : ""));
  }
  counts.bags = static_cast<int>(bags.size());
  counts.runs = static_cast<int>(runs.size());

  // Episodes first: human-teacher queries take their true rewards from them.
  std::vector<std::vector<Episode>> run_episodes;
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
      for (const StepEntry* s : episode.steps)
        data.episodes_.add(Eigen::Map<const Eigen::VectorXf>(s->obs.data(), obs_dim),
                           Eigen::Map<const Eigen::VectorXf>(s->action.data(), action_dim),
                           static_cast<float>(s->true_reward), s == episode.steps.back());
  counts.episodes = total_episodes;

  size_t total_queries = 0;
  for (const auto& run : runs) total_queries += run.queries.size();
  if (total_queries == 0)
    fail(str("no ", kQueriesTopic, " messages in ", runs.front().bag_list(), ": nothing to train on"));
  LabelledQueries labelled;
  for (size_t r = 0; r < runs.size(); ++r) {
    const RunData& run = runs[r];
    check_label_ids(run);
    const auto queries = checked_queries(run, run_episodes[r], counts.queries_without_true_rewards);
    counts.queries += static_cast<int>(run.queries.size());
    counts.labels += static_cast<int>(run.labels.size());
    counts.duplicate_labels += run.duplicate_labels;
    counts.unanswered_queries += static_cast<int>(run.queries.size() - run.labels.size());
    for (const auto& q : queries) {
      const auto label = run.labels.find(q.query_id);
      if (label == run.labels.end()) continue;
      const Preference p = from_choice(label->second.choice);
      if (p == Preference::kSkip)
        ++counts.skipped;
      else
        labelled.add(q, p, run.queries.at(q.query_id).bag);
    }
  }
  if (counts.labels == 0)
    fail(str("no ", kLabelsTopic, " messages in ", runs.front().bag_list(), ": no labels"));
  if (labelled.whole.empty()) fail(str("all ", counts.labels, " labels are SKIP: nothing to train on"));
  data.judged_pairs_ = from_query_msgs(labelled.judged);
  data.whole_segments_ = labelled.one_shape;
  if (data.whole_segments_) data.pairs_ = from_query_msgs(labelled.whole);
  data.preferences_ = std::move(labelled.preferences);
  data.query_ids_ = std::move(labelled.ids);
  data.label_window_start_ = labelled.window_start;
  data.label_window_steps_ = labelled.window_steps;
  data.counts_ = counts;
  data.bag_lines_ = std::move(lines);
  data.read_seconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return data;
}

std::string BagDataset::summary() const {
  std::ostringstream out;
  out << "read " << counts_.bags << " bag(s) in " << std::fixed << std::setprecision(1) << read_seconds_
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
