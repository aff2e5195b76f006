// Bags -> RecordedRuns (rosbag C++ API, no master): the contract topics of every bag, grouped into runs by their
// /surf/config text, each message checked. BagDataset is built from the result in bag_dataset_build.cpp.
#include "bag_dataset.h"

#include <rosbag/bag.h>
#include <rosbag/exceptions.h>
#include <rosbag/view.h>
#include <std_msgs/String.h>
#include <surf_msgs/PreferenceLabel.h>
#include <surf_msgs/QueryRound.h>
#include <surf_msgs/RewardModel.h>
#include <surf_msgs/Transition.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <map>
#include <sstream>
#include <stdexcept>

#include "surf/common/check.h"
#include "surf/common/fnv1a.h"
#include "surf/tasks/task.h"
#include "surf_reward/message_conversion.h"

namespace surf_reward {
namespace {

using surf::str;
using surf::teacher::Preference;
namespace fs = std::filesystem;

[[noreturn]] void fail(const std::string& message) { throw std::runtime_error(message); }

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
    std::fprintf(stderr, "%s: %s: %llu/%llu messages (%.0f%%), %.0f s, ETA %.0f s\n",
                 options_.tool.c_str(), what_.c_str(), static_cast<unsigned long long>(done),
                 static_cast<unsigned long long>(total_),
                 total_ > 0 ? 100.0 * double(done) / double(total_) : 100.0, elapsed, eta);
  }
  void finish() {
    if (printed_)
      std::fprintf(stderr, "%s: %s: %llu messages in %.0f s\n", options_.tool.c_str(), what_.c_str(),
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
RecordedRun& run_of_bag(rosbag::Bag& bag, const std::string& path, std::vector<RecordedRun>& runs) {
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
      run.sources.push_back(path);
      return run;
    }
  RecordedRun run = RecordedRun::from_config_text(text, path);
  if (!runs.empty() && run.config.task != runs.front().config.task)
    fail(str("bags of different tasks: ", runs.front().source_list(), " (", runs.front().config.task, ") and ",
             path, " (", run.config.task, "); train each task separately"));
  runs.push_back(std::move(run));
  return runs.back();
}

void add_queries(const surf_msgs::QueryRound& round, RecordedRun& run, const std::string& bag) {
  for (const auto& q : round.queries) {
    if (q.task != run.config.task)
      fail(str("bag ", bag, ": query ", q.query_id, " is of task '", q.task, "', the run's is ",
               run.config.task));
    auto [it, inserted] = run.queries.emplace(q.query_id, QueryRecord{q, bag});
    if (!inserted &&
        !(same_segment(it->second.query.first, q.first) && same_segment(it->second.query.second, q.second)))
      fail(str("bag ", bag, ": query id ", q.query_id, " appears twice with different segments (also in ",
               it->second.source, ")"));
  }
}

void add_label(const surf_msgs::PreferenceLabel& label, RecordedRun& run, const std::string& bag) {
  try {
    from_choice(label.choice);
  } catch (const std::exception& e) {
    fail(str("bag ", bag, ": label of query ", label.query_id, ": ", e.what()));
  }
  auto [it, inserted] = run.labels.emplace(label.query_id, LabelRecord{label, bag});
  if (inserted) return;
  if (it->second.label.choice != label.choice)
    fail(str("bag ", bag, ": query ", label.query_id, " has two different labels (",
             surf::teacher::to_string(from_choice(it->second.label.choice)), " in ", it->second.source, ", ",
             surf::teacher::to_string(from_choice(label.choice)), " here)"));
  ++run.duplicate_labels;
}

void add_transition(const surf_msgs::Transition& t, RecordedRun& run, const std::string& bag, int obs_dim,
                    int action_dim, bool keep_state) {
  try {
    validate_transition(t, obs_dim, action_dim);
  } catch (const std::exception& e) {
    fail(str("bag ", bag, ": ", e.what()));
  }
  StepRecord s;
  s.episode = t.episode;
  s.episode_step = t.episode_step;
  s.obs = t.obs;
  s.action = t.action;
  s.next_obs = t.next_obs;
  s.true_reward = t.true_reward;
  s.model_reward = t.model_reward;
  s.success = t.success != 0;
  s.time_limit = t.time_limit != 0;
  s.done = t.done != 0;
  if (keep_state) s.state = t.state;
  const auto it = run.steps.find(t.step);
  if (it == run.steps.end()) {
    run.steps.emplace(t.step, std::move(s));
  } else if (!(it->second == s)) {
    fail(str("bag ", bag, ": two different transitions of step ", t.step));
  }
}

void add_reward_model(const surf_msgs::RewardModel& m, RecordedRun& run) {
  RewardModelRecord r;
  r.version = m.version;
  r.feedback_round = m.feedback_round;
  r.step = m.step;
  r.format = m.format;
  r.bytes = m.data.size();
  r.fnv1a = surf::fnv1a(m.data.data(), m.data.size());
  r.stamp = m.header.stamp.toSec();
  run.reward_models.emplace(r.version, r);  // a version repeated in another bag of the run is the same model
}

// Reads the contract's topics of one bag into its run. Returns the messages read.
uint64_t read_bag(const std::string& path, std::vector<RecordedRun>& runs, const BagDatasetOptions& options,
                  int& obs_dim, int& action_dim) {
  rosbag::Bag bag;
  open_bag(bag, path);
  uint64_t read = 0;
  try {
    RecordedRun& run = run_of_bag(bag, path, runs);
    if (obs_dim == 0) {
      const auto spec = surf::make_task(run.config.task)->spec();
      obs_dim = spec.obs_dim;
      action_dim = spec.action_dim;
    }
    std::vector<std::string> topics{kQueriesTopic, kLabelsTopic, kTransitionsTopic};
    if (options.read_reward_models) topics.push_back(kRewardModelTopic);
    rosbag::View view(bag, rosbag::TopicQuery(topics));
    Progress progress(options, "reading " + path, view.size());
    for (const auto& m : view) {
      const std::string& topic = m.getTopic();
      if (topic == kQueriesTopic) add_queries(*instantiate<surf_msgs::QueryRound>(m, path), run, path);
      if (topic == kLabelsTopic) add_label(*instantiate<surf_msgs::PreferenceLabel>(m, path), run, path);
      if (topic == kTransitionsTopic)
        add_transition(*instantiate<surf_msgs::Transition>(m, path), run, path, obs_dim, action_dim,
                       options.keep_states);
      if (topic == kRewardModelTopic) add_reward_model(*instantiate<surf_msgs::RewardModel>(m, path), run);
      progress.update(++read);
    }
    progress.finish();
  } catch (const rosbag::BagException& e) {
    fail(str("cannot read bag ", path, " after ", read, " messages (", e.what(), "): it may be truncated. ",
             reindex_hint(path)));
  }
  return read + 1;  // + the configuration
}

}  // namespace

std::string reindex_hint(const std::string& bag) {
  return str("Repair it with `rosbag reindex ", bag, "` (it keeps the original as *.orig.*) and run again");
}

RecordedRuns read_recorded_runs(const std::vector<std::string>& bags, const BagDatasetOptions& options) {
  if (bags.empty()) fail("no bag given");
  const auto start = std::chrono::steady_clock::now();
  RecordedRuns out;
  out.runs.reserve(bags.size());  // run_of_bag hands out references into it
  int obs_dim = 0, action_dim = 0;
  for (const auto& path : bags) {
    const auto before = out.runs.size();
    const uint64_t messages = read_bag(path, out.runs, options, obs_dim, action_dim);
    out.messages += static_cast<int64_t>(messages);
    out.lines.push_back(
        str("  ", path, ": ", messages, " messages", out.runs.size() > before ? " (new run)" : ""));
  }
  out.sources = static_cast<int>(bags.size());
  out.source_kind = "bag";
  out.read_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

BagDataset BagDataset::read(const std::vector<std::string>& bags, const BagDatasetOptions& options) {
  return from_runs(read_recorded_runs(bags, options));
}

}  // namespace surf_reward
