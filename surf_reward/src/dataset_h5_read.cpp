// read_dataset_h5: the HDF5 layout of dataset_h5.h (docs/datasets.md) -> recorded runs, every reference and
// shape checked.
#include <chrono>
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
using h5::Node;
using surf::str;
constexpr hsize_t kAny = Node::kAny;

// A read episode: its run, its number in the run and its steps (in the run's step map).
struct EpisodeInfo {
  int run = 0;
  uint32_t number = 0;
  uint64_t first_step = 0;
  hsize_t steps = 0;
};

void read_states(const Node& g, hsize_t T, std::vector<StepRecord*>& steps, const std::string& task) {
  const auto time = g.read<double>("time", {T});
  const auto episode_step = g.read<uint32_t>("episode_step", {T});
  const auto episode_over = g.read<uint8_t>("episode_over", {T});
  for (hsize_t t = 0; t < T; ++t) {
    steps[t]->state.task = task;
    steps[t]->state.time = time[t];
    steps[t]->state.episode_step = episode_step[t];
    steps[t]->state.episode_over = episode_over[t] != 0;
  }
  for (const StateField& f : state_fields()) {
    const auto shape = g.shape(f.name);
    if (shape.size() != 2 || shape[0] != T)
      g.fail(str(g.child_path(f.name), " has ", shape.size(), " dimensions / ", shape.empty() ? 0 : shape[0],
                 " rows, expected 2 / ", T));
    const hsize_t width = shape[1];
    const auto values = g.read<double>(f.name, {T, width});
    for (hsize_t t = 0; t < T; ++t)
      (steps[t]->state.*f.member).assign(values.begin() + t * width, values.begin() + (t + 1) * width);
  }
}

EpisodeInfo read_episode(const Node& episodes, int64_t k, int num_runs, int obs_dim, int action_dim,
                         std::vector<RecordedRun>& runs) {
  const Node g = episodes.group(episode_group(k));
  EpisodeInfo e;
  const int64_t run = g.int_attribute("run");
  if (run < 0 || run >= num_runs) g.fail(str(g.path(), "@run = ", run, ", the file has ", num_runs, " runs"));
  e.run = int(run);
  e.number = uint32_t(g.int_attribute("run_episode"));
  e.first_step = uint64_t(g.int_attribute("first_step"));
  const int64_t total = g.int_attribute("total_steps");
  if (total <= 0) g.fail(str(g.path(), "@total_steps = ", total));
  const hsize_t T = hsize_t(total), od = hsize_t(obs_dim), ad = hsize_t(action_dim);
  e.steps = T;
  const auto obs = g.read<float>("observations", {T + 1, od});
  const auto action = g.read<float>("actions", {T, ad});
  const auto reward = g.read<double>("rewards", {T});
  const auto terminations = g.read<uint8_t>("terminations", {T});
  const auto truncations = g.read<uint8_t>("truncations", {T});
  const Node infos = g.group(kInfos);
  const auto success = infos.read<uint8_t>("success", {T});
  const auto time_limit = infos.read<uint8_t>("time_limit", {T});
  const auto model_reward = infos.read<float>("model_reward", {T});
  std::vector<StepRecord*> steps;
  for (hsize_t t = 0; t < T; ++t) {
    const bool done = terminations[t] != 0 || truncations[t] != 0;
    if (done != (t + 1 == T))
      g.fail(str(g.path(), ": step ", t, (done ? " ends the episode before its last step "
                                               : " is the last step but does not end the episode"),
                 "(terminations / truncations)"));
    StepRecord s;
    s.episode = e.number;
    s.episode_step = uint32_t(t);
    s.obs.assign(obs.begin() + t * od, obs.begin() + (t + 1) * od);
    s.next_obs.assign(obs.begin() + (t + 1) * od, obs.begin() + (t + 2) * od);
    s.action.assign(action.begin() + t * ad, action.begin() + (t + 1) * ad);
    s.true_reward = reward[t];
    s.model_reward = model_reward[t];
    s.success = success[t] != 0;
    s.time_limit = time_limit[t] != 0;
    s.done = done;
    const auto [it, inserted] = runs[e.run].steps.emplace(e.first_step + t, std::move(s));
    if (!inserted) g.fail(str(g.path(), ": run step ", e.first_step + t, " is also in another episode"));
    steps.push_back(&it->second);
  }
  if (g.has(kStates)) read_states(g.group(kStates), T, steps, runs[e.run].config.task);
  return e;
}

surf_msgs::Segment segment_of(const Node& queries, const RecordedRun& run, const EpisodeInfo& e, uint32_t start,
                              uint32_t length, int obs_dim, int action_dim, uint64_t id, const char* which) {
  if (uint64_t(start) + length > e.steps)
    queries.fail(str("query ", id, ": ", which, " segment ", start, "+", length, " runs past the end of its ",
                     e.steps, "-step episode"));
  surf_msgs::Segment s;
  s.episode = e.number;
  s.start_step = start;
  s.steps = length;
  s.obs_dim = obs_dim;
  s.action_dim = action_dim;
  for (uint32_t t = 0; t < length; ++t) {
    const StepRecord& r = run.steps.at(e.first_step + start + t);
    s.obs.insert(s.obs.end(), r.obs.begin(), r.obs.end());
    s.action.insert(s.action.end(), r.action.begin(), r.action.end());
    s.true_reward.push_back(static_cast<float>(r.true_reward));
  }
  return s;
}

// The rows of a table group: the length of its one-dimensional `key` dataset.
hsize_t table_rows(const Node& g, const char* key) {
  const auto shape = g.shape(key);
  if (shape.size() != 1) g.fail(str(g.child_path(key), " is not one-dimensional"));
  return shape[0];
}

// The run a table row belongs to, checked against the file's runs; `row` names the row in the message.
RecordedRun& run_of_row(const Node& g, std::vector<RecordedRun>& runs, int32_t run, const std::string& row) {
  if (run < 0 || run >= int(runs.size())) g.fail(str(row, ": run ", run, ", the file has ", runs.size(), " runs"));
  return runs[run];
}

void read_queries(const Node& file, const std::vector<EpisodeInfo>& episodes, int obs_dim, int action_dim,
                  std::vector<RecordedRun>& runs) {
  const Node g = file.group(kQueries);
  const hsize_t n = table_rows(g, "query_id");
  const auto run = g.read<int32_t>("run", {n});
  const auto id = g.read<uint64_t>("query_id", {n});
  const auto round = g.read<uint32_t>("round", {n});
  const auto first_episode = g.read<int64_t>("first_episode", {n});
  const auto first_start = g.read<uint32_t>("first_start", {n});
  const auto second_episode = g.read<int64_t>("second_episode", {n});
  const auto second_start = g.read<uint32_t>("second_start", {n});
  const auto length = g.read<uint32_t>("length", {n});
  const auto window_start = g.read<uint32_t>("label_window_start", {n});
  const auto window_steps = g.read<uint32_t>("label_window_steps", {n});
  const auto episode = [&](int64_t k, hsize_t i, const char* which) -> const EpisodeInfo& {
    if (k < 0 || k >= int64_t(episodes.size()))
      g.fail(str("query ", id[i], ": ", which, "_episode ", k, " is not an episode of the file (",
                 episodes.size(), ")"));
    if (episodes[k].run != run[i])
      g.fail(str("query ", id[i], " of run ", run[i], ": ", which, "_episode ", k, " belongs to run ",
                 episodes[k].run));
    return episodes[k];
  };
  for (hsize_t i = 0; i < n; ++i) {
    RecordedRun& r = run_of_row(g, runs, run[i], str("query ", id[i]));
    surf_msgs::SegmentPairQuery q;
    q.query_id = id[i];
    q.feedback_round = round[i];
    q.task = r.config.task;
    q.first = segment_of(g, r, episode(first_episode[i], i, "first"), first_start[i], length[i], obs_dim,
                         action_dim, id[i], "first");
    q.second = segment_of(g, r, episode(second_episode[i], i, "second"), second_start[i], length[i], obs_dim,
                          action_dim, id[i], "second");
    q.label_window_start = window_start[i];
    q.label_window_steps = window_steps[i];
    if (!r.queries.emplace(q.query_id, QueryRecord{q, file.file()}).second)
      g.fail(str("query id ", q.query_id, " appears twice in run ", run[i]));
  }
}

void read_labels(const Node& file, std::vector<RecordedRun>& runs) {
  const Node g = file.group(kLabels);
  const hsize_t n = table_rows(g, "query_id");
  const auto run = g.read<int32_t>("run", {n});
  const auto id = g.read<uint64_t>("query_id", {n});
  const auto round = g.read<uint32_t>("round", {n});
  const auto label = g.read<int8_t>("label", {n});
  const auto choice = g.read_strings("choice", n);
  const auto teacher_kind = g.read<uint8_t>("teacher_kind", {n});
  const auto teacher_id = g.read_strings("teacher_id", n);
  const auto shown = g.read<double>("shown_time", {n});
  const auto answered = g.read<double>("answered_time", {n});
  g.read<int64_t>("query_index", {n});  // present and of the right length (the reader matches by query id)
  g.read_strings("teacher_kind_name", n);
  for (hsize_t i = 0; i < n; ++i) {
    RecordedRun& r = run_of_row(g, runs, run[i], str("label of query ", id[i]));
    surf::teacher::Preference p;
    try {
      p = surf::teacher::parse_preference(choice[i]);
    } catch (const std::exception& e) {
      g.fail(str("label of query ", id[i], ": ", e.what()));
    }
    const int8_t expected =
        p == surf::teacher::Preference::kSkip ? kSkipLabel : int8_t(surf::teacher::label_value(p));
    if (label[i] != expected)
      g.fail(str("label of query ", id[i], ": label ", int(label[i]), " but choice '", choice[i], "' (",
                 int(expected), ")"));
    surf_msgs::PreferenceLabel l;
    l.query_id = id[i];
    l.feedback_round = round[i];
    l.choice = to_choice(p);
    l.teacher_kind = teacher_kind[i];
    l.teacher_id = teacher_id[i];
    l.shown_stamp.fromSec(shown[i]);
    l.answered_stamp.fromSec(answered[i]);
    if (!r.labels.emplace(l.query_id, LabelRecord{l, file.file()}).second)
      g.fail(str("two labels of query ", id[i], " in run ", run[i]));
  }
}

void read_reward_models(const Node& file, std::vector<RecordedRun>& runs) {
  const Node g = file.group(kRewardModels);
  const hsize_t n = table_rows(g, "version");
  const auto run = g.read<int32_t>("run", {n});
  const auto version = g.read<uint32_t>("version", {n});
  const auto round = g.read<uint32_t>("round", {n});
  const auto step = g.read<uint64_t>("step", {n});
  const auto bytes = g.read<uint64_t>("bytes", {n});
  const auto hash = g.read<uint64_t>("fnv1a", {n});
  const auto time = g.read<double>("time", {n});
  const auto format = g.read_strings("format", n);
  for (hsize_t i = 0; i < n; ++i) {
    run_of_row(g, runs, run[i], str("reward model version ", version[i])).reward_models[version[i]] =
        RewardModelRecord{version[i], round[i], step[i], format[i], bytes[i], hash[i], time[i]};
  }
}

}  // namespace

RecordedRuns read_dataset_h5(const std::string& path) {
  const auto start = std::chrono::steady_clock::now();
  const Node file = h5::open_file(path);
  if (!file.has_attribute("format") || file.string_attribute("format") != kDatasetFormat)
    file.fail(str("not a surf-ros preference dataset (no root attribute format = '", kDatasetFormat, "')"));
  const int64_t version = file.int_attribute("layout_version");
  if (version != kDatasetLayoutVersion)
    file.fail(str("layout version ", version, "; this build reads layout version ", kDatasetLayoutVersion,
                  ": export the bags again with this build, or read the file with the build that wrote it"));
  const std::string task = file.string_attribute("task");
  surf::TaskSpec spec;
  try {
    spec = surf::make_task(task)->spec();
  } catch (const std::exception& e) {
    file.fail(str("task '", task, "': ", e.what()));
  }
  const int64_t obs_dim = file.int_attribute("obs_dim"), action_dim = file.int_attribute("action_dim");
  if (obs_dim != spec.obs_dim || action_dim != spec.action_dim)
    file.fail(str("obs_dim / action_dim ", obs_dim, " / ", action_dim, ", but task ", task, " has ", spec.obs_dim,
                  " / ", spec.action_dim));

  RecordedRuns out;
  out.source_kind = "dataset";
  out.sources = 1;
  const Node runs = file.group(kRuns);
  const int64_t num_runs = file.int_attribute("num_runs");
  if (num_runs < 1) file.fail(str("num_runs = ", num_runs));
  for (int r = 0; r < num_runs; ++r) {
    const Node g = runs.group(run_group(r));
    RecordedRun run = RecordedRun::from_config_text(g.string_attribute("config"), path);
    if (run.config.task != task)
      g.fail(str(g.path(), " is of task ", run.config.task, ", the file's is ", task));
    run.duplicate_labels = int(g.int_attribute("duplicate_labels"));
    out.runs.push_back(std::move(run));
  }
  const Node episodes = file.group(kEpisodes);
  const int64_t total = file.int_attribute("total_episodes");
  const auto children = episodes.children();
  if (int64_t(children.size()) != total)
    episodes.fail(str(episodes.path(), " holds ", children.size(), " groups, total_episodes says ", total));
  std::vector<EpisodeInfo> infos;
  for (int64_t k = 0; k < total; ++k)
    infos.push_back(read_episode(episodes, k, int(num_runs), int(obs_dim), int(action_dim), out.runs));
  read_queries(file, infos, int(obs_dim), int(action_dim), out.runs);
  read_labels(file, out.runs);
  read_reward_models(file, out.runs);
  int queries = 0, labels = 0;
  for (const auto& run : out.runs) queries += int(run.queries.size()), labels += int(run.labels.size());
  out.lines.push_back(str("  ", path, ": layout version ", version, ", ", num_runs, " run(s), ", total,
                          " episodes, ", queries, " queries, ", labels, " labels"));
  out.read_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace surf_reward
