// surf_bench_label_efficiency: the paper's core claim offline. Reward ensembles trained from N oracle labels
// (supervised, +TDA, +SSL, SURF = both) are compared by their preference accuracy on held-out segment pairs
// of walker-walk episodes that the project's own SAC produced with the true reward. Usage: see usage()
// (--help).
#include "bench_report.h"
#include "label_efficiency_options.h"
#include "training_journal.h"
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "surf/common/check.h"
#include "surf/common/fnv1a.h"
#include "surf/loop/experiment.h"
#include "surf/loop/algorithm_configs.h"
#include "surf/loop/experiment_config.h"
#include "surf/reward/episode_store.h"
#include "surf/reward/pair_store.h"
#include "surf/reward/preference_score.h"
#include "surf/reward/reward_ensemble.h"
#include "surf/reward/reward_update.h"
#include "surf/teacher/scripted_teacher.h"

using namespace surf;
using namespace surf::reward;

namespace {

// The shipped yaml's walker-walk SURF settings (one translation: surf/loop/algorithm_configs.h): the segments
// (H = 50 judged, 60 stored) and the reward training of every model here.
const ExperimentConfig& surf_settings() {
  static const ExperimentConfig config =
      load_experiment_config(default_experiment_config_path(), "fast", {"task=walker-walk", "method=surf"});
  return config;
}
const SegmentGeometry& segment() {
  static const SegmentGeometry geometry = segment_geometry(surf_settings());
  return geometry;
}
constexpr int kHeldOutEvery = 5;    // every 5th recorded episode goes to the held-out pool
constexpr int kPoolEpisodes = 100;  // EpisodeStore's maximum, as the reference's query pool


using bench::Record;
using bench::write_json;

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

using bench::load_average;

std::string duration_text(double seconds) {
  char buf[32];
  const int s = static_cast<int>(std::max(0.0, seconds) + 0.5);
  if (s >= 3600) {
    std::snprintf(buf, sizeof(buf), "%dh%02dm", s / 3600, (s / 60) % 60);
  } else {
    std::snprintf(buf, sizeof(buf), "%dm%02ds", s / 60, s % 60);
  }
  return buf;
}

// ---- dataset
// ------------------------------------------------------------------------------------------------

// Remembers where each training episode ended and prints progress with an ETA.
class DatasetRecorder : public ExperimentObserver {
 public:
  explicit DatasetRecorder(int64_t total_steps) : total_(total_steps), start_(now_s()), last_print_(start_) {}
  void on_episode(const EpisodeSummary& e) override {
    ends_.push_back(e.step);
    returns_.push_back(e.true_return);
  }
  void on_step(int64_t step, const rl::SacUpdateStats*) override {
    const double t = now_s();
    if (t - last_print_ < 10.0 || step == 0) return;
    last_print_ = t;
    const double rate = step / (t - start_);
    std::fprintf(stderr, "[dataset] step %lld / %lld (%.0f steps/s), last return %.1f, ETA %s\n",
                 static_cast<long long>(step), static_cast<long long>(total_), rate,
                 returns_.empty() ? 0.0 : returns_.back(), duration_text((total_ - step) / rate).c_str());
  }
  const std::vector<int64_t>& ends() const { return ends_; }
  const std::vector<double>& returns() const { return returns_; }

 private:
  int64_t total_;
  double start_, last_print_;
  std::vector<int64_t> ends_;
  std::vector<double> returns_;
};

struct Dataset {
  EpisodeStore pool, heldout;
  Dataset(int obs_dim, int action_dim)
      : pool(obs_dim, action_dim, kPoolEpisodes), heldout(obs_dim, action_dim, kPoolEpisodes) {}
};

std::string heldout_path(const std::string& path) { return path + ".heldout"; }

// SAC (preset fast, true reward) on walker-walk for `steps` steps; every finished episode of the whole run is
// kept (random seed-step policy first, then ever better ones), every kHeldOutEvery-th in the held-out pool.
void build_dataset(const Options& o, Dataset& data, std::vector<Record>& records) {
  const std::vector<std::string> overrides = {
      "task=walker-walk", "method=sac", "steps=" + std::to_string(o.dataset_steps),
      "seed=" + std::to_string(o.seed),
      // One deterministic evaluation at the very end only: the dataset is the training episodes.
      "schedule.eval_every=" + std::to_string(o.dataset_steps), "schedule.eval_episodes=1"};
  const ExperimentConfig config = load_experiment_config(default_experiment_config_path(), "fast", overrides);
  std::fprintf(stderr, "[dataset] building: SAC (hidden 256x256, batch %d) on walker-walk, %lld steps\n",
               config.sac.batch, static_cast<long long>(o.dataset_steps));
  Experiment experiment(config);
  DatasetRecorder recorder(o.dataset_steps);
  experiment.run(&recorder);
  const rl::ReplayBuffer& replay = experiment.replay();
  const auto obs = replay.observations();
  const auto actions = replay.actions();
  const auto rewards = replay.rewards();
  int64_t begin = 0;
  for (size_t e = 0; e < recorder.ends().size(); ++e) {
    const int64_t end = recorder.ends()[e];
    require(end <= replay.size(), "dataset: an episode ends beyond the replay buffer");
    EpisodeStore& target = (e % kHeldOutEvery == kHeldOutEvery - 1) ? data.heldout : data.pool;
    for (int64_t row = begin; row < end; ++row)
      target.add(obs.row(row).transpose(), actions.row(row).transpose(), rewards(row, 0), row + 1 == end);
    begin = end;
  }
  std::filesystem::path path(o.dataset);
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
  data.pool.save(o.dataset);
  data.heldout.save(heldout_path(o.dataset));
  const auto& r = recorder.returns();
  std::printf(
      "dataset: built in %s, %zu episodes (returns first %.1f, best %.1f, last %.1f) -> %s (+ .heldout)\n",
      duration_text(experiment.wall_seconds()).c_str(), r.size(), r.empty() ? 0.0 : r.front(),
      r.empty() ? 0.0 : *std::max_element(r.begin(), r.end()), r.empty() ? 0.0 : r.back(), o.dataset.c_str());
  records.push_back({"dataset_build_s", experiment.wall_seconds(), "s"});
}

// ---- pairs and evaluation
// -----------------------------------------------------------------------------------

// ---- the experiment grid
// ------------------------------------------------------------------------------------

struct Variant {
  std::string name;
  bool ssl, tda;
};
const std::vector<Variant> kVariants = {
    {"supervised", false, false}, {"tda", false, true}, {"ssl", true, false}, {"surf", true, true}};

struct Job {
  int seed_index;
  int labels;
  Variant variant;
  nn::Precision precision;
  std::string cell;  // result key: "<variant>/<N>" or "surf_<precision>/100"
};

// Mean and sample std (n - 1; 0 for one value).
std::pair<double, double> mean_std(const std::vector<double>& v) {
  if (v.empty()) return {NAN, NAN};
  double mean = 0.0;
  for (double x : v) mean += x;
  mean /= v.size();
  double ss = 0.0;
  for (double x : v) ss += (x - mean) * (x - mean);
  return {mean, v.size() > 1 ? std::sqrt(ss / (v.size() - 1)) : 0.0};
}

class Results {
 public:
  void add(const std::string& cell, double accuracy, double seconds) {
    acc_[cell].push_back(accuracy);
    secs_[cell].push_back(seconds);
  }
  bool has(const std::string& cell) const { return acc_.count(cell) > 0; }
  std::pair<double, double> accuracy(const std::string& cell) const { return mean_std(acc_.at(cell)); }
  int count(const std::string& cell) const { return has(cell) ? static_cast<int>(acc_.at(cell).size()) : 0; }
  std::string text(const std::string& cell) const {
    if (!has(cell)) return "-";
    const auto [m, s] = accuracy(cell);
    char buf[48];
    std::snprintf(buf, sizeof(buf), "%.3f ± %.3f", m, s);
    return buf;
  }
  void append_records(std::vector<Record>& records) const {
    for (const auto& [cell, values] : acc_) {
      const auto [m, s] = mean_std(values);
      records.push_back({"label_acc/" + cell, m, "fraction"});
      records.push_back({"label_acc_std/" + cell, s, "fraction"});
      records.push_back({"train_s/" + cell, mean_std(secs_.at(cell)).first, "s"});
    }
  }

 private:
  std::map<std::string, std::vector<double>> acc_, secs_;
};

void print_table(const Options& o, const Results& results, FILE* out) {
  std::fprintf(out, "\npreference accuracy on held-out pairs (mean ± std over seeds, n-1)\n%-12s", "variant");
  for (int n : o.labels) std::fprintf(out, " | %15s", ("N=" + std::to_string(n)).c_str());
  std::fprintf(out, "\n");
  for (const Variant& v : kVariants) {
    if (!std::count(o.variants.begin(), o.variants.end(), v.name)) continue;
    std::fprintf(out, "%-12s", v.name.c_str());
    for (int n : o.labels)
      std::fprintf(out, " | %15s", results.text(v.name + "/" + std::to_string(n)).c_str());
    std::fprintf(out, "\n");
  }
  for (const char* p : {"fp32", "bf16"}) {
    const std::string cell = std::string("surf_") + p + "/100";
    if (results.has(cell))
      std::fprintf(out, "%-12s   N=100: %s (seeds: %d)\n", ("surf " + std::string(p)).c_str(),
                   results.text(cell).c_str(), results.count(cell));
  }
}

void print_verdict(const Results& results) {
  const std::string a = "surf/100", b = "supervised/200";
  if (!results.has(a) || !results.has(b)) {
    std::printf(
        "\ntarget \"SURF at N=100 at least as accurate as supervised at N=200\": not measured (needs N=100 "
        "and N=200)\n");
    return;
  }
  const double surf = results.accuracy(a).first, supervised = results.accuracy(b).first;
  std::printf(
      "\ntarget \"SURF at N=100 at least as accurate as supervised at N=200\": %s (SURF@100 %s vs "
      "supervised@200 %s)\n",
      surf >= supervised ? "yes" : "no", results.text(a).c_str(), results.text(b).c_str());
}

// Labelled (oracle on the centre 50 of 60 steps) and unlabelled stores for one (seed, N).
struct TrainingData {
  PairStore labelled, unlabelled;
  TrainingData(int feature_dim, int n, int64_t n_unlabelled)
      : labelled(segment().stored_steps(), feature_dim, n, true),
        unlabelled(segment().stored_steps(), feature_dim, std::max<int64_t>(1, n_unlabelled), false) {}
};

void make_training_data(const EpisodeStore& pool, int n, int ratio, Rng& rng, TrainingData& data) {
  teacher::TeacherConfig oracle = teacher::teacher_preset("oracle");
  oracle.segment = segment();
  const teacher::ScriptedTeacher teacher(oracle);
  const SegmentPairs queries = pool.sample_pairs(n, segment().stored_steps(), rng);
  const auto preferences = teacher.label(queries.reward_first, queries.reward_second, rng);
  data.labelled.add_labelled(queries, preferences);
  data.unlabelled.add(pool.sample_pairs(n * ratio, segment().stored_steps(), rng));
}

double estimated_seconds(const Job& job, int64_t iterations,
                         const std::map<bool, std::pair<double, int64_t>>& cost) {
  // Seconds per iteration measured so far for ssl / non-ssl jobs; an unmeasured kind is guessed from the
  // other (an SSL step runs 4x as many pairs as the labelled batch plus an inference pass).
  auto per_iteration = [&](bool ssl) -> double {
    const auto it = cost.find(ssl);
    if (it != cost.end() && it->second.second > 0) return it->second.first / it->second.second;
    const auto other = cost.find(!ssl);
    if (other != cost.end() && other->second.second > 0)
      return other->second.first / other->second.second * (ssl ? 5.0 : 0.2);
    return ssl ? 0.8 : 0.15;
  };
  return per_iteration(job.variant.ssl) * iterations;
}

struct Outcome {
  double accuracy = 0.0, seconds = 0.0;
  RewardUpdateStats stats;
};

// Trains one fresh ensemble for `job` and scores it on the held-out pairs. The same (seed, N) gives the same
// pairs, labels and initial ensemble to every variant and precision.
Outcome train_and_score(const Job& job, const Options& o, const SurfUpdateConfig& base,
                        const EpisodeStore& pool, const HeldOutPairs& heldout, int obs_dim, int action_dim) {
  const uint64_t cell_seed = o.seed * 1000003ull + job.seed_index * 10007ull + job.labels;
  Rng data_rng(cell_seed);
  TrainingData training(pool.feature_dim(), job.labels, int64_t(job.labels) * o.unlabelled_ratio);
  make_training_data(pool, job.labels, o.unlabelled_ratio, data_rng, training);
  RewardEnsembleConfig ensemble_config;
  ensemble_config.obs_dim = obs_dim;
  ensemble_config.action_dim = action_dim;
  ensemble_config.precision = job.precision;
  Rng init_rng(cell_seed + 1);
  RewardEnsemble ensemble(ensemble_config, init_rng);
  SurfUpdateConfig update = base;
  update.ssl = job.variant.ssl;
  update.tda = job.variant.tda;
  Rng train_rng(cell_seed + 2);
  Outcome out;
  const double t0 = now_s();
  out.stats = surf_update(ensemble, training.labelled, update.ssl ? &training.unlabelled : nullptr, update,
                          train_rng);
  out.seconds = now_s() - t0;
  out.accuracy = score_preferences(ensemble, heldout).accuracy;
  return out;
}

// The episodes' content (not the files' bytes, which change with the file version): a journal's results are only
// valid for the same episodes.
std::string dataset_hash(const Dataset& data) {
  const uint64_t pool = data.pool.content_hash(), heldout = data.heldout.content_hash();
  char text[17];
  std::snprintf(text, sizeof(text), "%016llx", static_cast<unsigned long long>(surf::fnv1a(&heldout, 8, pool)));
  return text;
}

// The settings that change a training's result (the grid's extent -- seeds, N, variants -- does not).
std::string journal_fingerprint(const Options& o, const Dataset& data) {
  return str("seed=", o.seed, " iterations=", o.iterations, " unlabelled_ratio=", o.unlabelled_ratio,
             " heldout=", o.heldout_pairs, " episodes=", dataset_hash(data));
}

std::string journal_key(const Job& job) {
  return str("seed_index=", job.seed_index, " labels=", job.labels, " variant=", job.variant.name,
             " precision=", nn::to_string(job.precision));
}

}  // namespace

int main(int argc, char** argv) {
  std::setvbuf(stdout, nullptr, _IOLBF,
               0);  // the table lines appear as they are printed, also into a log file
  Options o;
  try {
    bool help = false;
    o = parse_options(argc, argv, help);
    if (help) {
      usage();
      return 0;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "surf_bench_label_efficiency: %s\n", e.what());
    usage();
    return 2;
  }
  try {
    const double start = now_s();
    std::printf("surf_bench_label_efficiency: %u hardware threads, bf16 %s, load average (1 min) %s\n",
                std::thread::hardware_concurrency(), nn::cpu_supports_bf16() ? "yes" : "no",
                load_average().c_str());
    std::vector<Record> records;
    const auto probe = make_task("walker-walk");
    const int obs_dim = probe->spec().obs_dim, action_dim = probe->spec().action_dim;
    Dataset data(obs_dim, action_dim);
    if (std::filesystem::exists(o.dataset) && std::filesystem::exists(heldout_path(o.dataset))) {
      data.pool.load(o.dataset);
      data.heldout.load(heldout_path(o.dataset));
      std::printf("dataset: loaded %s (%d pool + %d held-out episodes)\n", o.dataset.c_str(),
                  data.pool.num_episodes(), data.heldout.num_episodes());
    } else {
      build_dataset(o, data, records);
    }
    require(data.pool.num_episodes() > 0 && data.heldout.num_episodes() > 0,
            str("dataset: needs episodes in both pools (pool ", data.pool.num_episodes(), ", held-out ",
                data.heldout.num_episodes(), "); use more --dataset-steps (>= ", kHeldOutEvery * 1000, ")"));
    records.push_back({"dataset_pool_episodes", double(data.pool.num_episodes()), "episodes"});
    records.push_back({"dataset_heldout_episodes", double(data.heldout.num_episodes()), "episodes"});

    Rng heldout_rng(o.seed * 7919 + 17);
    const HeldOutPairs heldout = make_held_out_pairs(data.heldout, o.heldout_pairs, segment().label_steps, heldout_rng);
    int second = 0;
    for (int y : heldout.second_better) second += y;
    std::printf("held-out: %d pairs of %d steps from %d episodes (second better in %.1f %%)\n",
                heldout.pairs.size(), segment().label_steps, data.heldout.num_episodes(),
                100.0 * second / heldout.pairs.size());

    const nn::Precision main_precision = nn::resolve(nn::parse_precision(o.precision));
    std::vector<Job> jobs;
    for (int s = 0; s < o.seeds; ++s) {
      for (int n : o.labels)
        for (const Variant& v : kVariants)
          if (std::count(o.variants.begin(), o.variants.end(), v.name))
            jobs.push_back({s, n, v, main_precision, v.name + "/" + std::to_string(n)});
      // SURF at N=100 in both precisions; the main run's own cell is reused for its precision.
      std::vector<nn::Precision> extra;
      if (o.precision_check) extra.push_back(nn::Precision::kFp32);
      if (o.precision_check && nn::cpu_supports_bf16()) extra.push_back(nn::Precision::kBf16);
      for (nn::Precision p : extra) {
        const bool reused = p == main_precision && std::count(o.labels.begin(), o.labels.end(), 100) > 0 &&
                            std::count(o.variants.begin(), o.variants.end(), "surf") > 0;
        jobs.push_back(
            {s, 100, kVariants.back(), p, "surf_" + nn::to_string(p) + "/100" + (reused ? "=" : "")});
      }
    }
    if (o.precision_check && !nn::cpu_supports_bf16()) std::printf("note: this CPU has no bf16: surf_bf16/100 is not measured\n");

    SurfUpdateConfig base = surf_update_config(surf_settings(), segment());
    base.iterations = o.iterations;
    std::printf(
        "training: %lld Adam steps per model (fixed, not reward_update*N/128), labelled batch %d, mu %d, "
        "tau %.2f, lambda %.1f, unlabelled = %d x N, precision %s, %d seeds\n",
        static_cast<long long>(o.iterations), base.batch_size, base.mu, base.tau, base.lambda,
        o.unlabelled_ratio, nn::to_string(main_precision).c_str(), o.seeds);

    std::unique_ptr<bench::TrainingJournal> journal;
    if (!o.journal_path.empty()) {
      journal = std::make_unique<bench::TrainingJournal>(o.journal_path, journal_fingerprint(o, data));
      size_t reused = 0;
      for (const Job& job : jobs) reused += job.cell.back() != '=' && journal->find(journal_key(job));
      std::printf("journal: %s holds %zu trainings, %zu of this run's are reused\n", o.journal_path.c_str(),
                  journal->size(), reused);
    }
    auto journaled = [&](const Job& job) -> const bench::JournalEntry* {
      return journal ? journal->find(journal_key(job)) : nullptr;
    };

    Results results;
    std::map<bool, std::pair<double, int64_t>> cost;                // ssl -> (seconds, iterations) so far
    std::map<std::string, std::pair<double, double>> cell_of_seed;  // "<seed>|<cell>" -> (accuracy, s)
    double train_seconds = 0.0;
    // After the last job of every seed but the last: the table and the JSON so far (an interrupted run keeps
    // them).
    auto write_partial_if_seed_done = [&](size_t j) {
      if (j + 1 >= jobs.size() || jobs[j + 1].seed_index == jobs[j].seed_index) return;
      print_table(o, results, stdout);
      if (!o.json_path.empty()) {
        std::vector<Record> partial = records;
        results.append_records(partial);
        write_json(o.json_path, partial);
      }
    };
    for (size_t j = 0; j < jobs.size(); ++j) {
      const Job& job = jobs[j];
      std::string cell = job.cell;
      if (cell.back() == '=') {  // same model as the main run's surf/100 of this seed
        cell.pop_back();
        const auto it = cell_of_seed.find(std::to_string(job.seed_index) + "|surf/100");
        require(it != cell_of_seed.end(), "internal: reused cell missing");
        results.add(cell, it->second.first, it->second.second);
        write_partial_if_seed_done(j);
        continue;
      }
      if (const bench::JournalEntry* done = journaled(job)) {
        results.add(cell, done->accuracy, done->seconds);
        cell_of_seed[std::to_string(job.seed_index) + "|" + cell] = {done->accuracy, done->seconds};
        std::fprintf(stderr, "[%zu/%zu] seed %d %-22s acc %.3f (from the journal)\n", j + 1, jobs.size(),
                     job.seed_index, (cell + " " + nn::to_string(job.precision)).c_str(), done->accuracy);
        write_partial_if_seed_done(j);
        continue;
      }
      const Outcome outcome = train_and_score(job, o, base, data.pool, heldout, obs_dim, action_dim);
      const double seconds = outcome.seconds, accuracy = outcome.accuracy;
      const RewardUpdateStats& stats = outcome.stats;
      results.add(cell, accuracy, seconds);
      cell_of_seed[std::to_string(job.seed_index) + "|" + cell] = {accuracy, seconds};
      if (journal) journal->add(journal_key(job), {accuracy, seconds});
      auto& c = cost[job.variant.ssl];
      c.first += seconds;
      c.second += o.iterations;
      train_seconds += seconds;

      double remaining = 0.0;
      for (size_t k = j + 1; k < jobs.size(); ++k)
        if (jobs[k].cell.back() != '=' && !journaled(jobs[k])) remaining += estimated_seconds(jobs[k], o.iterations, cost);
      std::fprintf(
          stderr,
          "[%zu/%zu] seed %d %-22s acc %.3f (train acc %.3f, confident %.2f) %.1f s, load %s, ETA %s\n",
          j + 1, jobs.size(), job.seed_index, (cell + " " + nn::to_string(job.precision)).c_str(), accuracy,
          stats.accuracy, stats.confident_fraction, seconds, load_average().c_str(),
          duration_text(remaining).c_str());
      write_partial_if_seed_done(j);
    }
    print_table(o, results, stdout);
    print_verdict(results);
    results.append_records(records);
    records.push_back({"total_s", now_s() - start, "s"});
    std::printf("\ntotal %s (training %s), load average (1 min) at the end: %s\n",
                duration_text(now_s() - start).c_str(), duration_text(train_seconds).c_str(),
                load_average().c_str());
    if (!o.json_path.empty()) write_json(o.json_path, records);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "surf_bench_label_efficiency: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
