// export_dataset: the episodes, queries, labels and reward-model versions of recorded runs (their bags, or an
// in-process run's data log) as one
// HDF5 file readable without ROS (docs/datasets.md). Exit codes: 0 done, 1 error (data, writing), 2 bad usage.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "bag_dataset.h"
#include "dataset_h5.h"
#include "run_data_folder.h"

namespace {

namespace fs = std::filesystem;

constexpr const char* kUsage =
    "usage: export_dataset --bag FILE [--bag FILE ...] --out FILE.h5 [--states] [--quiet] [--help]\n"
    "       export_dataset --run DIR --out FILE.h5 [--states] [--quiet]\n"
    "  --bag FILE   a bag of a run (/surf/config, /surf/queries, /surf/labels, /surf/transitions,\n"
    "               /surf/reward_model); several bags of one task are combined (runs told apart by their\n"
    "               /surf/config)\n"
    "  --run DIR    a run folder: its DIR/run.bag (the split graph's and experiment_driver's recording), or\n"
    "               without a bag its data log DIR/data/ (an in-process run of surf_run --record-data;\n"
    "               label and model times are 0 there)\n"
    "  --out FILE   the HDF5 file to write (must not exist; written to a temporary file, then renamed)\n"
    "  --states     also write every step's simulator state (when the transitions carry one)\n"
    "  --quiet      no progress lines on stderr\n"
    "The layout (one group per episode as in Minari, queries, labels, reward-model versions, the resolved\n"
    "configuration and commit as attributes) is described field by field in docs/datasets.md.\n";

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Arguments {
  std::vector<std::string> bags;
  std::string run, out;
  bool states = false, quiet = false, help = false;
};

Arguments parse_arguments(int argc, char** argv) {
  Arguments a;
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    if (flag == "--help" || flag == "-h") {
      a.help = true;
    } else if (flag == "--states") {
      a.states = true;
    } else if (flag == "--quiet") {
      a.quiet = true;
    } else if (flag == "--bag" || flag == "--run" || flag == "--out") {
      if (i + 1 >= argc) throw UsageError(flag + " needs a value");
      const std::string value = argv[++i];
      if (flag == "--bag") a.bags.push_back(value);
      if (flag == "--run") a.run = value;
      if (flag == "--out") a.out = value;
    } else {
      throw UsageError("unknown option " + flag);
    }
  }
  if (a.help) return a;
  if (a.bags.empty() == a.run.empty()) throw UsageError("give either --bag (one or more) or --run");
  if (a.out.empty()) throw UsageError("--out is required");
  return a;
}

// The bags of a run folder: run.bag, or the pieces of a split recording (run_*.bag); none when the folder has
// an in-process data log instead.
std::vector<std::string> bags_of_run(const std::string& dir) {
  if (!fs::is_directory(dir)) throw std::runtime_error("--run " + dir + ": no such folder");
  std::vector<std::string> bags;
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    if (entry.path().extension() == ".bag" && (name == "run.bag" || name.rfind("run_", 0) == 0))
      bags.push_back(entry.path().string());
  }
  std::sort(bags.begin(), bags.end());
  if (bags.empty() && !surf_reward::has_run_data_log(dir))
    throw std::runtime_error(
        "--run " + dir +
        ": no run.bag and no data/run.log (an in-process run records its data only with scripts/run "
        "--record-data; its checkpoint/ keeps only the last 100 episodes and the labelled pairs, without "
        "query ids; or record the run through ROS: roslaunch launch/experiment.launch)");
  return bags;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace surf_reward;
  Arguments args;
  try {
    args = parse_arguments(argc, argv);
    if (args.help) return std::printf("%s", kUsage) < 0 ? 1 : 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "export_dataset: %s (see --help)\n", e.what());
    return 2;
  }
  try {
    if (fs::exists(args.out))
      throw std::runtime_error("--out " + args.out + " exists: choose a new file (an export never overwrites)");
    const std::vector<std::string> bags = args.run.empty() ? args.bags : bags_of_run(args.run);
    BagDatasetOptions read_options;
    read_options.progress = !args.quiet;
    read_options.tool = "export_dataset";
    read_options.keep_states = args.states;
    read_options.read_reward_models = true;
    const RecordedRuns runs =
        bags.empty() ? read_run_data_folder(args.run, read_options) : read_recorded_runs(bags, read_options);
    DatasetExportOptions options;
    options.states = args.states;
    options.progress = !args.quiet;
    const DatasetExportSummary s = write_dataset_h5(runs, args.out, options);
    std::printf(
        "exported %d %s(s), %d run(s): %d episodes (%lld steps; %d incomplete dropped), %d queries, %d labels, "
        "%d reward-model versions -> %s (%.1f MB)\n",
        runs.sources, runs.source_kind.c_str(), s.runs, s.episodes, static_cast<long long>(s.steps),
        s.incomplete_episodes, s.queries, s.labels, s.reward_models, args.out.c_str(),
        double(fs::file_size(args.out)) / 1e6);
    if (args.states && s.episodes_without_states > 0)
      std::printf("  %d episode(s) without simulator states (their transitions carried none)\n",
                  s.episodes_without_states);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "export_dataset: error: %s\n", e.what());
    return 1;
  }
}
