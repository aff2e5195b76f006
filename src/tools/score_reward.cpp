// surf_score_reward: how well trained reward models order segment pairs they were not trained on, against the
// true reward. Every model is scored on the same pairs, so several runs' models can be compared. With --versus,
// each pair sets a segment of one episode set against one of another: does a model whose policy plateaued rate
// a better policy's behaviour above its own (issue 18 item 5: reward-model gap or agent gap)?
#include <cstdio>
#include <exception>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "bench/bench_report.h"
#include "cli.h"
#include "surf/common/check.h"
#include "surf/loop/reward_model_folder.h"
#include "surf/reward/episode_store.h"
#include "surf/reward/preference_score.h"
#include "surf/tasks/task.h"

namespace {

const char* kUsage = R"(usage: surf_score_reward --model FOLDER [--model FOLDER ...] --episodes FILE [options]

Scores reward models against the true reward on segment pairs cut from recorded episodes: the fraction of
pairs a model orders as the true returns do (pairs with equal true returns are redrawn; a predicted tie
counts as "first"), and the Pearson correlation of predicted and true segment returns. All models see the
same pairs.

  --model FOLDER      a run folder with config.yaml and checkpoint/reward.ckpt (a pebble / surf run, a
                      replay.launch or train_offline output); repeatable, all of the same task
  --episodes FILE     an episode store (EpisodeStore::save): a run's checkpoint/episodes.ckpt (its last 100
                      training episodes) or the label-efficiency benchmark's held-out file
  --pairs K           pairs to score (default 5000)
  --segment H         steps per segment (default 50, what the teachers judge)
  --seed S            seed of the pair draw (default 1)
  --precision P       auto (each run's own setting) | fp32 | bf16 (default auto)
  --versus FILE       another episode store (e.g. a better run's checkpoint/episodes.ckpt): each pair's first
                      segment comes from --episodes and its second from FILE, and the table adds how often
                      the model and the true reward prefer the FILE segment
  --json FILE         write [{name, value, unit}]: accuracy/<i>, return_pearson/<i> (i = 0-based --model order),
                      with --versus also prefers_versus/<i> and prefers_versus/true
  -h, --help
)";

struct Options {
  std::vector<std::string> models;
  std::string episodes, versus, json;
  int pairs = 5000, segment = 50;
  uint64_t seed = 1;
  std::string precision = "auto";
};

Options parse(int argc, char** argv, bool& help) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&]() -> std::string {
      surf::require(i + 1 < argc, arg + " needs a value");
      return argv[++i];
    };
    if (arg == "-h" || arg == "--help") {
      help = true;
    } else if (arg == "--model") {
      o.models.push_back(value());
    } else if (arg == "--episodes") {
      o.episodes = value();
    } else if (arg == "--versus") {
      o.versus = value();
    } else if (arg == "--pairs") {
      o.pairs = surf::cli::positive_int(arg, value());
    } else if (arg == "--segment") {
      o.segment = surf::cli::positive_int(arg, value());
    } else if (arg == "--seed") {
      o.seed = static_cast<uint64_t>(surf::cli::positive_int(arg, value()));
    } else if (arg == "--precision") {
      o.precision = value();
      surf::nn::parse_precision(o.precision);  // validates
    } else if (arg == "--json") {
      o.json = value();
    } else {
      throw std::invalid_argument("unknown argument '" + arg + "' (see --help)");
    }
  }
  if (!help) {
    surf::require(!o.models.empty(), "give at least one --model FOLDER");
    surf::require(!o.episodes.empty(), "give --episodes FILE");
    surf::require(std::filesystem::exists(o.episodes), "--episodes: no file '" + o.episodes + "'");
    surf::require(o.versus.empty() || std::filesystem::exists(o.versus), "--versus: no file '" + o.versus + "'");
  }
  return o;
}

int run(const Options& o) {
  const auto precision = surf::nn::parse_precision(o.precision);
  std::vector<surf::LoadedRewardModel> models;
  for (const auto& folder : o.models) {
    models.push_back(surf::load_reward_model_folder(folder, precision));
    surf::require(models.back().task == models.front().task,
                  surf::str(folder, ": task ", models.back().task, ", the first model's is ",
                            models.front().task, " (all models must be of one task)"));
  }
  const auto spec = surf::make_task(models.front().task)->spec();
  surf::reward::EpisodeStore episodes(spec.obs_dim, spec.action_dim);
  episodes.load(o.episodes);
  surf::Rng rng(o.seed);
  const bool versus = !o.versus.empty();
  surf::reward::EpisodeStore other(spec.obs_dim, spec.action_dim);
  if (versus) other.load(o.versus);
  const auto held_out = versus ? surf::reward::make_cross_pairs(episodes, other, o.pairs, o.segment, rng)
                               : surf::reward::make_held_out_pairs(episodes, o.pairs, o.segment, rng);
  std::printf("%s: %d episodes of %s", o.episodes.c_str(), episodes.num_episodes(), models.front().task.c_str());
  if (versus) std::printf(" versus %s: %d episodes", o.versus.c_str(), other.num_episodes());
  std::printf("; %d pairs of %d steps (seed %llu)\n", held_out.pairs.size(), o.segment,
              static_cast<unsigned long long>(o.seed));
  std::vector<surf::bench::Record> records;
  double true_second = 0;
  if (versus) {
    std::printf("%-3s %-8s %9s %15s %15s  %s\n", "i", "method", "accuracy", "return pearson", "prefers versus",
                "model");
  } else {
    std::printf("%-3s %-8s %9s %15s  %s\n", "i", "method", "accuracy", "return pearson", "model");
  }
  for (size_t i = 0; i < models.size(); ++i) {
    const auto score = surf::reward::score_preferences(*models[i].ensemble, held_out);
    if (versus) {
      std::printf("%-3zu %-8s %9.4f %15.4f %15.4f  %s\n", i, models[i].method.c_str(), score.accuracy,
                  score.return_pearson, score.predicted_second, o.models[i].c_str());
      records.push_back({"prefers_versus/" + std::to_string(i), score.predicted_second, "fraction"});
    } else {
      std::printf("%-3zu %-8s %9.4f %15.4f  %s\n", i, models[i].method.c_str(), score.accuracy,
                  score.return_pearson, o.models[i].c_str());
    }
    records.push_back({"accuracy/" + std::to_string(i), score.accuracy, "fraction"});
    records.push_back({"return_pearson/" + std::to_string(i), score.return_pearson, "correlation"});
    true_second = score.true_second;
  }
  if (versus) {
    std::printf("the true reward prefers the versus segment in %.4f of the pairs\n", true_second);
    records.push_back({"prefers_versus/true", true_second, "fraction"});
  }
  if (!o.json.empty()) surf::bench::write_json(o.json, records);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return surf::cli::main_with_usage("surf_score_reward", kUsage, argc, argv, parse, run);
}
