// surf_state_coverage: where in state space a run's policy went, and where its labels were: a 2-D histogram of
// two observation coordinates over the run's replay buffer (every state the agent visited, by step window) and
// over the judged windows of its labelled segment pairs (by the round that asked them). Issue 18 item 5 asks
// where the gap of a plateaued run is: did its policy ever visit the states that earn the reward, and did its
// queries ever show them to the teacher?
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli.h"
#include "surf/common/check.h"
#include "surf/loop/algorithm_configs.h"
#include "surf/loop/experiment.h"
#include "surf/loop/experiment_config.h"
#include "surf/loop/feedback_rounds.h"
#include "surf/reward/pair_store.h"
#include "surf/rl/replay_buffer.h"
#include "surf/tasks/task.h"

namespace {

namespace fs = std::filesystem;
using surf::require;
using surf::str;

const char* kUsage = R"(usage: surf_state_coverage --run FOLDER --x COORD --y COORD --out FILE.csv [options]

Counts the states of a run's checkpoint in a 2-D histogram of two observation coordinates: every state in
checkpoint/replay.ckpt (the agent's whole history, row i = environment step i), split into step windows, and
every judged step of the labelled segment pairs in labelled_pairs.ckpt (checkpoint/, or reward_node/ for a
graph run), each pair in the window of the round that asked it (rounds from the run's feedback.csv). Values
outside a range are counted in its first or last bin. Checkpoints are not committed: measure a run on the
machine that made it.

  --run FOLDER        a run folder (config.yaml, feedback.csv, checkpoint/); sac runs have no labels, so
                      only the replay rows are written
  --x COORD, --y COORD  an observation block of the task, with an index for blocks of several values:
                      height, velocity:1 (walker-walk: torso height, the rootx joint's speed)
  --x-range LO:HI     histogram range of x (default 0:1.6); bins of (HI - LO) / --x-bins
  --y-range LO:HI     histogram range of y (default -2:4)
  --x-bins N, --y-bins N  bins per axis (default 32 and 48: with the default ranges, edges at 1.2 and 1.0,
                      walker's stand height and walk speed)
  --windows S0,S1,... step boundaries of the windows (default: 0, the first round's step, one past the last
                      round's step, the run's last step); every window is [Sk, Sk+1)
  --out FILE.csv      rows: source (replay | labelled), window_start, window_end, x_lo, x_hi, y_lo, y_hi,
                      count; one row per non-empty bin, and one row with x_lo = x_hi = y_lo = y_hi = "all"
                      per source and window with the window's total (so empty windows show)
  -h, --help
)";

struct Coordinate {
  std::string text;
  int column = 0;
};

struct Axis {
  Coordinate coordinate;
  double lo = 0, hi = 0;
  int bins = 0;
  int bin(double v) const {
    const int b = static_cast<int>(std::floor((v - lo) / (hi - lo) * bins));
    return std::clamp(b, 0, bins - 1);
  }
  double edge(int b) const { return lo + (hi - lo) * b / bins; }
};

struct Options {
  std::string run, out, x = "", y = "";
  std::string x_range = "0:1.6", y_range = "-2:4";
  int x_bins = 32, y_bins = 48;
  std::vector<int64_t> windows;
};

std::pair<double, double> range(const std::string& flag, const std::string& text) {
  const size_t colon = text.find(':');
  double lo = 0, hi = 0;
  size_t a = 0, b = 0;
  try {
    require(colon != std::string::npos, "");
    lo = std::stod(text.substr(0, colon), &a);
    hi = std::stod(text.substr(colon + 1), &b);
  } catch (const std::exception&) {
    a = b = 0;
  }
  require(colon != std::string::npos && a == colon && b == text.size() - colon - 1 && std::isfinite(lo) &&
              std::isfinite(hi) && lo < hi,
          str(flag, ": '", text, "' is not LO:HI with LO < HI"));
  return {lo, hi};
}

std::vector<int64_t> step_list(const std::string& text) {
  std::vector<int64_t> steps;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    size_t used = 0;
    long long v = -1;
    try {
      v = std::stoll(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    require(used == item.size() && v >= 0, str("--windows: '", item, "' is not a step (an integer >= 0)"));
    require(steps.empty() || v > steps.back(), str("--windows: steps must increase, got ", v, " after ",
                                                   steps.empty() ? 0 : steps.back()));
    steps.push_back(v);
  }
  require(steps.size() >= 2, "--windows: give at least two steps (one window)");
  return steps;
}

Options parse(int argc, char** argv, bool& help) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&]() -> std::string {
      require(i + 1 < argc, arg + " needs a value");
      return argv[++i];
    };
    if (arg == "-h" || arg == "--help") {
      help = true;
    } else if (arg == "--run") {
      o.run = value();
    } else if (arg == "--out") {
      o.out = value();
    } else if (arg == "--x") {
      o.x = value();
    } else if (arg == "--y") {
      o.y = value();
    } else if (arg == "--x-range") {
      o.x_range = value();
    } else if (arg == "--y-range") {
      o.y_range = value();
    } else if (arg == "--x-bins") {
      o.x_bins = surf::cli::positive_int(arg, value());
    } else if (arg == "--y-bins") {
      o.y_bins = surf::cli::positive_int(arg, value());
    } else if (arg == "--windows") {
      o.windows = step_list(value());
    } else {
      throw std::invalid_argument("unknown argument '" + arg + "' (see --help)");
    }
  }
  if (!help) {
    require(!o.run.empty(), "give --run FOLDER");
    require(!o.x.empty() && !o.y.empty(), "give --x COORD and --y COORD (e.g. --x height --y velocity:1)");
    require(!o.out.empty(), "give --out FILE.csv");
    range("--x-range", o.x_range);
    range("--y-range", o.y_range);
  }
  return o;
}

// "name" or "name:i" -> the observation column, with the task's block names in the error.
Coordinate coordinate(const surf::TaskSpec& spec, const std::string& text) {
  const size_t colon = text.find(':');
  const std::string name = text.substr(0, colon);
  const surf::ObsBlock& block = spec.block(name);  // throws naming the blocks
  int index = 0;
  if (colon != std::string::npos) {
    size_t used = 0;
    try {
      index = std::stoi(text.substr(colon + 1), &used);
    } catch (const std::exception&) {
      used = 0;
    }
    require(used > 0 && used == text.size() - colon - 1 && index >= 0 && index < block.size,
            str("'", text, "': block ", name, " of ", spec.name, " has ", block.size, " values, index 0..",
                block.size - 1));
  } else {
    require(block.size == 1, str("'", text, "': block ", name, " of ", spec.name, " has ", block.size,
                                 " values: give one as ", name, ":i"));
  }
  return {text, block.offset + index};
}

class Histograms {
 public:
  Histograms(Axis x, Axis y, std::vector<int64_t> windows)
      : x_(std::move(x)), y_(std::move(y)), w_(std::move(windows)) {}

  // The window holding `step`, or -1 outside them all.
  int window(int64_t step) const {
    const auto it = std::upper_bound(w_.begin(), w_.end(), step);
    if (it == w_.begin() || it == w_.end()) return -1;
    return static_cast<int>(it - w_.begin()) - 1;
  }

  void add(const std::string& source, int window, double x, double y) {
    auto& cells = counts_[source];
    if (cells.empty()) cells.assign(w_.size() - 1, std::vector<int64_t>(size_t(x_.bins) * y_.bins, 0));
    ++cells[window][size_t(x_.bin(x)) * y_.bins + y_.bin(y)];
  }

  void write(const std::string& path, const std::vector<std::string>& sources) const {
    const std::string tmp = path + ".tmp";
    {
      std::ofstream out(tmp);
      require(out.good(), str("cannot write ", tmp));
      out << "source,window_start,window_end,x_lo,x_hi,y_lo,y_hi,count\n";
      for (const auto& source : sources) {
        const auto found = counts_.find(source);
        for (size_t w = 0; w + 1 < w_.size(); ++w) {
          int64_t total = 0;
          if (found != counts_.end()) {
            const auto& cells = found->second[w];
            for (int i = 0; i < x_.bins; ++i) {
              for (int j = 0; j < y_.bins; ++j) {
                const int64_t c = cells[size_t(i) * y_.bins + j];
                total += c;
                if (c > 0)
                  out << source << ',' << w_[w] << ',' << w_[w + 1] << ',' << x_.edge(i) << ',' << x_.edge(i + 1)
                      << ',' << y_.edge(j) << ',' << y_.edge(j + 1) << ',' << c << '\n';
              }
            }
          }
          out << source << ',' << w_[w] << ',' << w_[w + 1] << ",all,all,all,all," << total << '\n';
        }
      }
      require(out.good(), str("writing ", tmp, " failed"));
    }
    fs::rename(tmp, path);
  }

 private:
  Axis x_, y_;
  std::vector<int64_t> w_;
  std::map<std::string, std::vector<std::vector<int64_t>>> counts_;
};

int run(const Options& o) {
  const std::string config_file = o.run + "/config.yaml";
  require(fs::exists(config_file), str("no config.yaml in ", o.run, " (not a run folder)"));
  const surf::ExperimentConfig config = surf::load_resolved_config(config_file);
  const std::string checkpoint = surf::Experiment::checkpoint_location(o.run + "/checkpoint");
  const std::string replay_file = checkpoint + "/replay.ckpt";
  require(fs::exists(replay_file), str("no replay.ckpt in ", checkpoint));
  const surf::TaskSpec spec = surf::make_task(config.task)->spec();
  Axis x{coordinate(spec, o.x), 0, 0, o.x_bins}, y{coordinate(spec, o.y), 0, 0, o.y_bins};
  std::tie(x.lo, x.hi) = range("--x-range", o.x_range);
  std::tie(y.lo, y.hi) = range("--y-range", o.y_range);

  surf::rl::ReplayBuffer replay(spec.obs_dim, spec.action_dim, config.steps, config.rune.bonus);
  replay.load(replay_file);
  require(!replay.full() || replay.next_index() == 0,
          str(replay_file, " has wrapped (next write ", replay.next_index(), "): its rows are not steps 0, 1, ..."));
  const int64_t steps = replay.size();

  const std::string learner = surf::Experiment::learner_state_location(o.run);  // checkpoint/ or reward_node/
  const bool labelled = !learner.empty();
  std::vector<surf::FeedbackRoundRow> asked;
  if (labelled) asked = surf::read_feedback_rounds(o.run + "/feedback.csv");
  std::vector<int64_t> windows = o.windows;
  if (windows.empty()) {
    windows = {0};
    if (!asked.empty()) {
      windows.push_back(asked.front().step);
      windows.push_back(asked.back().step + 1);
    }
    windows.push_back(std::max<int64_t>(steps, windows.back() + 1));
  }
  Histograms histograms(x, y, windows);

  const auto obs = replay.observations();
  int64_t counted = 0;
  for (int64_t i = 0; i < steps; ++i) {
    const int w = histograms.window(i);
    if (w < 0) continue;
    histograms.add("replay", w, obs(i, x.coordinate.column), obs(i, y.coordinate.column));
    ++counted;
  }
  std::printf("%s: %s %s, %lld replay states (%lld inside the windows)", o.run.c_str(), config.task.c_str(),
              config.method.c_str(), static_cast<long long>(steps), static_cast<long long>(counted));

  std::vector<std::string> sources = {"replay"};
  if (labelled) {
    const surf::SegmentGeometry geometry = surf::segment_geometry(config);
    const int feature_dim = spec.obs_dim + spec.action_dim;
    surf::reward::PairStore pairs(geometry.stored_steps(), feature_dim, 500000, true);
    pairs.load(learner + "/labelled_pairs.ckpt");
    const std::vector<int> round_of =
        surf::round_of_each_pair(asked, pairs.size(), pairs.total_added(), learner + "/labelled_pairs.ckpt");
    for (int64_t pair = 0; pair < pairs.size(); ++pair) {
      const int w = histograms.window(asked[round_of[pair]].step);
      if (w < 0) continue;
      for (int which = 0; which < 2; ++which) {
        const float* seg = pairs.segment(pair, which);
        for (int t = geometry.label_start(); t < geometry.label_start() + geometry.label_steps; ++t) {
          const float* state = seg + int64_t(t) * feature_dim;
          histograms.add("labelled", w, state[x.coordinate.column], state[y.coordinate.column]);
        }
      }
    }
    sources.push_back("labelled");
    std::printf(", %lld labelled pairs in %zu rounds", static_cast<long long>(pairs.size()), asked.size());
  }
  histograms.write(o.out, sources);
  std::printf(" -> %s\n", o.out.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return surf::cli::main_with_usage("surf_state_coverage", kUsage, argc, argv, parse, run);
}
