// surf_bench_label_efficiency's command line: its options, their defaults and --help, kept apart from the
// benchmark itself. Included by bench_label_efficiency.cpp only (its internal linkage is that file's).
#pragma once

#include "bench_args.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "surf/common/check.h"
#include "surf/nn/precision.h"

namespace {

using namespace surf;

struct Options {
  std::string json_path;
  std::string journal_path;
  bool quick = false;
  bool precision_check = true;  // SURF at N=100 in fp32 and bf16
  int seeds = 5;
  std::vector<int> labels = {25, 50, 100, 200, 400};
  int64_t iterations = 200;
  std::string dataset = "results/label_efficiency/walker_walk_episodes.ckpt";
  bool dataset_given = false;
  int64_t dataset_steps = 50000;
  std::string precision = "auto";
  int heldout_pairs = 5000;
  int unlabelled_ratio = 100;
  uint64_t seed = 1;
  std::vector<std::string> variants = {"supervised", "tda", "ssl", "surf"};
};

void usage() {
  std::printf(
      "usage: surf_bench_label_efficiency [options]\n"
      "  Offline label efficiency on walker-walk (SURF paper's core claim). A dataset of SAC episodes (true\n"
      "  reward, preset fast) is built once and cached; every 5th episode is held out. For each number of "
      "oracle\n"
      "  labels N and each seed, a fresh 3 x (3x256) reward ensemble is trained with the SURF update in "
      "four\n"
      "  variants (supervised: ssl off, tda off; tda; ssl; surf: both), the same number of Adam steps each, "
      "then\n"
      "  scored by preference accuracy on held-out 50-step pairs (ties excluded). SURF at N=100 also runs in "
      "fp32\n"
      "  and bf16.\n"
      "  --json FILE          write [{name, value, unit}]: label_acc/<variant>/<N>, "
      "label_acc_std/<variant>/<N>\n"
      "                       (fraction; std over seeds, n-1), label_acc{,_std}/surf_{fp32,bf16}/100, "
      "train_s/...\n"
      "  --journal FILE       append every finished training to FILE (tab-separated) and skip the "
      "trainings\n"
      "                       already in it: an interrupted run resumes, and a larger grid reuses a "
      "smaller\n"
      "                       one's cells (a journal written with other settings is refused)\n"
      "  --quick              N in {25,100}, 2 seeds, 10 iterations, 1000 held-out pairs, a 6000-step "
      "dataset\n"
      "                       (its own cache file): a check that everything works\n"
      "  --seeds K            seeds per cell (default 5)\n"
      "  --variants A,B,...   subset of supervised,tda,ssl,surf (default all four)\n"
      "  --labels A,B,...     numbers of oracle labels (default 25,50,100,200,400)\n"
      "  --iterations I       Adam steps per training, all variants and N (default 200)\n"
      "  --unlabelled-ratio R unlabelled pairs = R x N (default 100, the paper's inv_label_ratio for small "
      "budgets)\n"
      "  --heldout K          held-out pairs (default 5000)\n"
      "  --dataset FILE       episode cache (default results/label_efficiency/walker_walk_episodes.ckpt; "
      "the\n"
      "                       held-out episodes go to FILE with '.heldout' appended); loaded if it exists\n"
      "  --dataset-steps S    SAC environment steps when the dataset is built (default 50000)\n"
      "  --precision P        auto | fp32 | bf16 for the reward ensembles (default auto)\n"
      "  --no-precision-check do not train SURF at N=100 in both precisions (e.g. for a subset of the grid)\n"
      "  --seed S             base seed (default 1)\n"
      "  Progress with an ETA goes to stderr.\n");
}

std::vector<std::string> parse_name_list(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    require(item == "supervised" || item == "tda" || item == "ssl" || item == "surf",
            str("--variants: unknown variant '", item, "' (supervised, tda, ssl, surf)"));
    out.push_back(item);
  }
  require(!out.empty(), "--variants: empty list");
  return out;
}

using bench::parse_positive;

std::vector<int> parse_int_list(const std::string& text) {
  std::vector<int> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    const int64_t value = parse_positive("--labels", item);
    require(value <= 1000000, str("--labels: ", value, " is more than 1000000"));
    out.push_back(static_cast<int>(value));
  }
  require(!out.empty(), "--labels: empty list");
  return out;
}


Options parse_options(int argc, char** argv, bool& help) {
  Options o;
  bool seeds_set = false, labels_set = false, iterations_set = false, steps_set = false, heldout_set = false;
  help = false;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&]() -> std::string {
      require(i + 1 < argc, str(arg, " needs a value"));
      return argv[++i];
    };
    if (arg == "--help" || arg == "-h") {
      help = true;
    } else if (arg == "--json") {
      o.json_path = value();
    } else if (arg == "--journal") {
      o.journal_path = value();
    } else if (arg == "--quick") {
      o.quick = true;
    } else if (arg == "--no-precision-check") {
      o.precision_check = false;
    } else if (arg == "--seeds") {
      o.seeds = static_cast<int>(parse_positive(arg, value()));
      seeds_set = true;
    } else if (arg == "--labels") {
      o.labels = parse_int_list(value());
      labels_set = true;
    } else if (arg == "--iterations") {
      o.iterations = parse_positive(arg, value());
      iterations_set = true;
    } else if (arg == "--unlabelled-ratio") {
      o.unlabelled_ratio = static_cast<int>(parse_positive(arg, value()));
    } else if (arg == "--heldout") {
      o.heldout_pairs = static_cast<int>(parse_positive(arg, value()));
      heldout_set = true;
    } else if (arg == "--dataset") {
      o.dataset = value();
      o.dataset_given = true;
    } else if (arg == "--dataset-steps") {
      o.dataset_steps = parse_positive(arg, value());
      steps_set = true;
    } else if (arg == "--precision") {
      o.precision = value();
      nn::parse_precision(o.precision);  // validates
    } else if (arg == "--variants") {
      o.variants = parse_name_list(value());
    } else if (arg == "--seed") {
      o.seed = static_cast<uint64_t>(parse_positive(arg, value()));
    } else {
      throw std::invalid_argument("unknown argument '" + arg + "' (see --help)");
    }
  }
  if (o.quick) {  // explicit flags still win
    if (!seeds_set) o.seeds = 2;
    if (!labels_set) o.labels = {25, 100};
    if (!iterations_set) o.iterations = 10;
    if (!heldout_set) o.heldout_pairs = 1000;
    if (!steps_set) o.dataset_steps = 6000;
    if (!o.dataset_given) o.dataset = "results/label_efficiency/walker_walk_episodes_quick.ckpt";
  }
  std::sort(o.labels.begin(), o.labels.end());
  o.labels.erase(std::unique(o.labels.begin(), o.labels.end()), o.labels.end());
  return o;
}

}  // namespace
