// train_offline: trains a reward model from recorded bags (no master), reports k-fold held-out label accuracy
// and agreement with true returns, and writes a folder that reward_model_server / agent_node load.
// Exit codes: 0 done, 1 error (data, training, output), 2 bad usage.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "bag_dataset.h"
#include "dataset_h5.h"
#include "run_data_folder.h"
#include "offline_trainer.h"

namespace {

using surf_reward::CheckpointSource;

constexpr const char* kUsage =
    "usage: train_offline --bag FILE [--bag FILE ...] | --dataset FILE.h5 | --run DIR\n"
    "                     | --checkpoint DIR[@ROUNDS] [--checkpoint DIR[@ROUNDS] ...]\n"
    "                     --method surf|pebble|supervised|qpa\n"
    "                     --out DIR\n"
    "                     [--folds K] [--seed N] [--precision auto|fp32|bf16] [--set key=value ...]\n"
    "                     [--agreement-pairs N] [--quiet] [--help]\n"
    "  --bag FILE        a bag of a run (/surf/config, /surf/queries, /surf/labels, /surf/transitions);\n"
    "                    several bags of one task are combined\n"
    "  --dataset FILE    instead of bags: an HDF5 file written by export_dataset (docs/datasets.md)\n"
    "  --run DIR         instead of bags: the data log DIR/data/ of an in-process run (surf_run --record-data)\n"
    "  --checkpoint DIR  instead of bags: a run folder's learner state: the labelled pairs and the episode store\n"
    "                    (the last feedback.pool episodes) of an in-process run's checkpoint/ or a graph run's\n"
    "                    reward_node/ (saved after every round), for runs without a bag or data log;\n"
    "                    @ROUNDS takes only the pairs of those rounds (feedback.csv's 0-based round numbers:\n"
    "                    4, 0-8, 0-3,9); several runs' labels train together, with the first's configuration\n"
    "                    and episode store\n"
    "  --method M        surf (SSL + TDA as configured), pebble (epochs, early stop),\n"
    "                    supervised (labels only, judged window, SURF's step schedule),\n"
    "                    qpa (QPA's crops and schedule, ensemble 1; the shipped qpa preset on other runs)\n"
    "  --out DIR         new or empty folder: config.yaml, checkpoint/reward.ckpt, train_offline.json\n"
    "  --folds K         k-fold cross-validation of the label accuracy (default 5; 0: none)\n"
    "  --seed N          seed of folds, initialisation and training (default: the recorded run's)\n"
    "  --precision P     network precision (default: the recorded run's)\n"
    "  --set key=value   experiment-config override, e.g. reward.surf_update=200 (repeatable)\n"
    "  --agreement-pairs N  random segment pairs for the agreement with true returns (default 1000)\n"
    "  --quiet           no progress lines on stderr\n";

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Arguments {
  std::vector<std::string> bags, overrides;
  std::string method, out, precision, dataset, run;
  std::vector<CheckpointSource> checkpoints;
  std::optional<uint64_t> seed;
  int folds = 5, agreement_pairs = 1000;
  bool quiet = false, help = false;
};

long long parse_integer(const std::string& flag, const std::string& text, long long lo) {
  char* end = nullptr;
  const long long v = std::strtoll(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || v < lo)
    throw UsageError(flag + " needs an integer >= " + std::to_string(lo) + ", got '" + text + "'");
  return v;
}

// "DIR" or "DIR@ROUNDS" (ROUNDS: comma-separated round numbers or ranges A-B). A DIR that exists with the
// '@' in its name is taken whole.
CheckpointSource parse_checkpoint_source(const std::string& text) {
  const size_t at = text.rfind('@');
  if (at == std::string::npos || std::filesystem::is_directory(text)) return {text, {}};
  CheckpointSource source{text.substr(0, at), {}};
  std::stringstream list(text.substr(at + 1));
  for (std::string item; std::getline(list, item, ',');) {
    const size_t dash = item.find('-');
    const std::string what = "--checkpoint " + text + ": round";
    const long long lo = parse_integer(what, item.substr(0, dash), 0);
    const long long hi = dash == std::string::npos ? lo : parse_integer(what, item.substr(dash + 1), lo);
    for (long long r = lo; r <= hi; ++r)
      if (std::find(source.rounds.begin(), source.rounds.end(), r) == source.rounds.end())
        source.rounds.push_back(static_cast<int>(r));
  }
  if (source.rounds.empty()) throw UsageError("--checkpoint " + text + ": no round after '@'");
  return source;
}

// The sources as train_offline.json names them.
std::vector<std::string> checkpoint_names(const std::vector<CheckpointSource>& sources) {
  std::vector<std::string> names;
  for (const auto& s : sources) {
    std::string name = s.run_folder;
    for (size_t k = 0; k < s.rounds.size(); ++k) name += (k ? "," : "@") + std::to_string(s.rounds[k]);
    names.push_back(name);
  }
  return names;
}

Arguments parse_arguments(int argc, char** argv) {
  Arguments a;
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    if (flag == "--help" || flag == "-h") {
      a.help = true;
      continue;
    }
    if (flag == "--quiet") {
      a.quiet = true;
      continue;
    }
    if (i + 1 >= argc) throw UsageError("unknown option or missing value: " + flag);
    const std::string value = argv[++i];
    if (flag == "--bag")
      a.bags.push_back(value);
    else if (flag == "--dataset")
      a.dataset = value;
    else if (flag == "--run")
      a.run = value;
    else if (flag == "--checkpoint")
      a.checkpoints.push_back(parse_checkpoint_source(value));
    else if (flag == "--method")
      a.method = value;
    else if (flag == "--out")
      a.out = value;
    else if (flag == "--folds")
      a.folds = static_cast<int>(parse_integer(flag, value, 0));
    else if (flag == "--seed")
      a.seed = static_cast<uint64_t>(parse_integer(flag, value, 0));
    else if (flag == "--precision")
      a.precision = value;
    else if (flag == "--set")
      a.overrides.push_back(value);
    else if (flag == "--agreement-pairs")
      a.agreement_pairs = static_cast<int>(parse_integer(flag, value, 0));
    else
      throw UsageError("unknown option " + flag);
  }
  if (a.help) return a;
  const int sources =
      int(!a.bags.empty()) + int(!a.dataset.empty()) + int(!a.run.empty()) + int(!a.checkpoints.empty());
  if (sources == 0) throw UsageError("at least one --bag is required (or a --dataset, a --run or a --checkpoint)");
  if (sources > 1) throw UsageError("give one of --bag, --dataset, --run and --checkpoint, not several");
  if (a.method.empty()) throw UsageError("--method is required");
  if (a.out.empty()) throw UsageError("--out is required");
  if (a.folds == 1) throw UsageError("--folds must be 0 (none) or >= 2");
  if (!a.precision.empty() && a.precision != "auto" && a.precision != "fp32" && a.precision != "bf16")
    throw UsageError("--precision must be auto, fp32 or bf16, got '" + a.precision + "'");
  return a;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace surf_reward;
  Arguments args;
  OfflineTrainerOptions options;
  try {
    args = parse_arguments(argc, argv);
    if (args.help) return std::printf("%s", kUsage) < 0 ? 1 : 0;
    options.method = parse_offline_method(args.method);
    options.folds = args.folds;
    options.agreement_pairs = args.agreement_pairs;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "train_offline: %s (see --help)\n", e.what());
    return 2;
  }
  try {
    OfflineTrainer::check_output_folder(args.out);
    const BagDataset data = !args.dataset.empty() ? BagDataset::from_runs(read_dataset_h5(args.dataset))
                            : !args.run.empty()   ? BagDataset::from_runs(read_run_data_folder(args.run))
                            : !args.checkpoints.empty() ? BagDataset::from_checkpoints(args.checkpoints)
                                                  : BagDataset::read(args.bags, BagDatasetOptions{!args.quiet, 2.0});
    std::printf("%s", data.summary().c_str());
    surf::ExperimentConfig config;
    try {
      config = training_config(data.config(), options.method, args.overrides, args.precision, args.seed);
    } catch (const std::invalid_argument& e) {
      throw UsageError(e.what());
    }
    std::printf("method %s, seed %llu, precision %s, %d folds; configuration:\n%s", args.method.c_str(),
                static_cast<unsigned long long>(config.seed), config.precision.c_str(), options.folds,
                config.to_yaml().c_str());
    OfflineTrainer trainer(data, config, options);
    const OfflineReport report = trainer.run();
    const std::vector<std::string> sources = !args.dataset.empty() ? std::vector<std::string>{args.dataset}
                                             : !args.run.empty()   ? std::vector<std::string>{args.run}
                                             : !args.checkpoints.empty() ? checkpoint_names(args.checkpoints)
                                                                   : args.bags;
    trainer.write(args.out, report, sources);
    std::printf(
        "held-out label accuracy %.3f +- %.3f (%zu folds); agreement with true returns %.3f (%d pairs); "
        "%.1f s; wrote %s\n",
        report.accuracy_mean, report.accuracy_std, report.folds.size(), report.agreement,
        report.agreement_pairs, report.total_seconds, args.out.c_str());
    return 0;
  } catch (const UsageError& e) {
    std::fprintf(stderr, "train_offline: %s (see --help)\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "train_offline: error: %s\n", e.what());
    return 1;
  }
}
