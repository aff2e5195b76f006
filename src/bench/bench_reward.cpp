// surf_bench_reward: one SURF reward step (100 labelled + 512 unlabelled pairs, 60 steps, 3 members) and one
// PEBBLE epoch over 1000 labels (segment 50), fp32 and bf16; PEBBLE's k-NN state-entropy call.
// Usage: surf_bench_reward [--json FILE] [--quick]
#include "bench_report.h"
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "surf/reward/reward_update.h"
#include "surf/rl/state_entropy.h"

using namespace surf;
using namespace surf::reward;

namespace {

using bench::Record;

double now_s() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

// Median of `reps` timed calls after `warmup` untimed ones, in seconds.
double median_time(int warmup, int reps, const std::function<void()>& f) {
  for (int i = 0; i < warmup; ++i) f();
  std::vector<double> times;
  for (int i = 0; i < reps; ++i) {
    const double start = now_s();
    f();
    times.push_back(now_s() - start);
  }
  std::sort(times.begin(), times.end());
  return times[times.size() / 2];
}

using bench::load_average;

// Random pairs with random labels (timing only: the values do not matter).
void fill_store(PairStore& store, int n, Rng& rng) {
  SegmentPairs pairs(n, store.length(), store.feature_dim());
  for (Matrix* m : {&pairs.first, &pairs.second})
    for (int64_t i = 0; i < m->size(); ++i) m->data()[i] = float(rng.normal());
  std::vector<int> labels;
  for (int i = 0; i < n; ++i) labels.push_back(int(rng.integer(0, 1)));
  if (store.labelled()) {
    store.add(pairs, labels);
  } else {
    store.add(pairs);
  }
}

void usage() {
  std::printf(
      "usage: surf_bench_reward [--json FILE] [--quick]\n"
      "  Times one SURF reward step (100 labelled + 512 unlabelled pairs of 60 steps, mu 4, 3 members 3x256,\n"
      "  obs 24 + action 6) and one PEBBLE epoch (1000 labelled pairs of 50 steps, batch 128) in fp32 and bf16\n"
      "  (medians), and the k-NN state-entropy reward (batch 1024 x buffer 10000, obs 24 and 78).\n"
      "  --json writes [{name, value, unit}]: surf_step_s/{fp32,bf16} (every unlabelled pair trained),\n"
      "  surf_step_no_confident_s/{fp32,bf16} (compact path, no pair above tau), pebble_epoch_s/{fp32,bf16},\n"
      "  state_entropy_s/{24,78}.\n");
}

}  // namespace

int main(int argc, char** argv) {
  std::string json_path;
  bool quick = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--help") || !std::strcmp(argv[i], "-h")) {
      usage();
      return 0;
    } else if (!std::strcmp(argv[i], "--json") && i + 1 < argc) {
      json_path = argv[++i];
    } else if (!std::strcmp(argv[i], "--quick")) {
      quick = true;
    } else {
      std::fprintf(stderr, "surf_bench_reward: unknown argument '%s'\n", argv[i]);
      usage();
      return 2;
    }
  }
  std::printf("surf_bench_reward: %u hardware threads, bf16 %s, load average (1 min) %s\n",
              std::thread::hardware_concurrency(), nn::cpu_supports_bf16() ? "yes" : "no", load_average().c_str());
  std::vector<Record> records;
  const int obs_dim = 24, action_dim = 6;
  std::vector<nn::Precision> precisions = {nn::Precision::kFp32};
  if (nn::cpu_supports_bf16()) precisions.push_back(nn::Precision::kBf16);
  const int reps = quick ? 3 : 7;

  for (nn::Precision p : precisions) {
    Rng rng(1);
    RewardEnsembleConfig config;
    config.obs_dim = obs_dim;
    config.action_dim = action_dim;
    config.precision = p;
    RewardEnsemble ensemble(config, rng);
    const std::string name = nn::to_string(p);

    PairStore labelled(60, obs_dim + action_dim, 1000, true), unlabelled(60, obs_dim + action_dim, 10000, false);
    fill_store(labelled, 100, rng);
    fill_store(unlabelled, 5120, rng);
    SurfUpdateConfig surf;
    surf.iterations = 1;
    surf.mu = 4;
    // Full cost: every unlabelled pair through the training pass (what a step costs once >= 60 % of the
    // pairs are confident). Then the compact path with no confident pair (a fresh model at tau 0.99).
    surf.skip_unconfident_pairs = false;
    const double surf_s = median_time(2, reps, [&] { surf_update(ensemble, labelled, &unlabelled, surf, rng); });
    std::printf("  SURF step   %-5s %8.3f s   (reference fp32 1.85 s; target <= 0.25 s bf16)\n", name.c_str(), surf_s);
    records.push_back({"surf_step_s/" + name, surf_s, "s"});
    surf.skip_unconfident_pairs = true;
    const double compact_s =
        median_time(2, reps, [&] { surf_update(ensemble, labelled, &unlabelled, surf, rng); });
    std::printf("  SURF step, no confident pair (compact path) %-5s %8.3f s\n", name.c_str(), compact_s);
    records.push_back({"surf_step_no_confident_s/" + name, compact_s, "s"});

    PairStore pebble_store(50, obs_dim + action_dim, 2000, true);
    fill_store(pebble_store, 1000, rng);
    PebbleUpdateConfig pebble;
    pebble.max_epochs = 1;
    pebble.stop_accuracy = 2.0;
    const double epoch_s =
        median_time(1, quick ? 2 : 5, [&] { pebble_update(ensemble, pebble_store, pebble, rng); });
    std::printf("  PEBBLE epoch %-5s %8.3f s   (reference fp32 3.9 s; target <= 0.5 s)\n", name.c_str(), epoch_s);
    records.push_back({"pebble_epoch_s/" + name, epoch_s, "s"});
  }

  for (int dim : {24, 78}) {
    Rng rng(2);
    nn::Matrix buffer(10000, dim), batch(1024, dim);
    for (int64_t i = 0; i < buffer.size(); ++i) buffer.data()[i] = float(rng.normal());
    for (int64_t i = 0; i < batch.size(); ++i) batch.data()[i] = float(rng.normal());
    rl::StateEntropyReward entropy;
    nn::Matrix reward;
    const double s = median_time(2, reps, [&] { entropy.compute(batch, buffer.data(), buffer.rows(), reward); });
    std::printf("  state entropy obs %d: %8.4f s (batch 1024 x buffer 10000)\n", dim, s);
    records.push_back({"state_entropy_s/" + std::to_string(dim), s, "s"});
  }
  std::printf("\nload average (1 min) at the end: %s\n", load_average().c_str());

  if (!json_path.empty()) {
    try {
      bench::write_json(json_path, records);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "%s: %s\n", "surf_bench_reward", e.what());
      return 1;
    }
  }
  return 0;
}
