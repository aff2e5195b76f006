// surf_bench_reward: one SURF reward step (100 labelled + 512 unlabelled pairs, 60 steps, 3 members) and one
// PEBBLE epoch over 1000 labels (segment 50), fp32 and bf16; PEBBLE's k-NN state-entropy call.
// Usage: surf_bench_reward [--json FILE] [--quick]
#include "bench_args.h"
#include "bench_report.h"
#include "roofline.h"
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "reward/pair_batch.h"
#include "surf/nn/threading.h"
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

// The pseudo-label threshold at which `fraction` of the (member, pair) pseudo-labels of the first 1024 pairs
// of `store` are confident for this ensemble (centre windows of `length` steps from `offset`): the quantile
// of max(p, 1 - p).
double tau_for_confident_fraction(RewardEnsemble& ensemble, const PairStore& store, int length, int offset,
                                  double fraction) {
  const int s = store.length(), d = store.feature_dim();
  const int64_t n = std::min<int64_t>(store.size(), 1024);
  Matrix segments[2] = {Matrix(n * s, d), Matrix(n * s, d)};
  for (int which = 0; which < 2; ++which)
    for (int64_t i = 0; i < n; ++i)
      std::copy_n(store.segment(i, which), int64_t(s) * d, segments[which].data() + i * s * d);
  std::vector<double> confidence;
  for (int m = 0; m < ensemble.size(); ++m) {
    const Matrix out0 = ensemble.member(m).predict(segments[0]),
                 out1 = ensemble.member(m).predict(segments[1]);
    for (int64_t i = 0; i < n; ++i) {
      double gap = 0;
      for (int k = offset; k < offset + length; ++k)
        gap += double(out1(i * s + k, 0)) - double(out0(i * s + k, 0));
      confidence.push_back(1.0 / (1.0 + std::exp(-std::abs(gap))));
    }
  }
  std::sort(confidence.begin(), confidence.end());
  return confidence[static_cast<size_t>((1.0 - fraction) * double(confidence.size()))];
}

void usage() {
  std::printf(
      "usage: surf_bench_reward [--json FILE] [--quick]\n"
      "  Times one SURF reward step (100 labelled + 512 unlabelled pairs of 60 steps, mu 4, 3 members "
      "3x256,\n"
      "  obs 24 + action 6) and one PEBBLE epoch (1000 labelled pairs of 50 steps, batch 128) in fp32 and "
      "bf16\n"
      "  (medians), and the k-NN state-entropy reward (batch 1024 x buffer 10000, obs 24 and 78).\n"
      "  With the matmul peak of the same run (4096^3), the FLOP each executes and its fraction of that "
      "peak.\n"
      "  --json writes [{name, value, unit}]: surf_step_s/{fp32,bf16} (every unlabelled pair trained),\n"
      "  surf_step_gflop, surf_step_peak_fraction/{fp32,bf16}, pebble_epoch_gflop,\n"
      "  pebble_epoch_peak_fraction/{fp32,bf16}, matmul_peak_gflops/{fp32,bf16},\n"
      "  surf_step_no_confident_s/{fp32,bf16} (compact path, no pair above tau), "
      "pebble_epoch_s/{fp32,bf16},\n"
      "  surf_step_{all_confident,confident_84}_s/{fp32,bf16} (the full path, every pair or 84 % of them\n"
      "  confident), the same _skip_zero_rows_s with reward.skip_zero_gradient_rows (alternated with them) "
      "and\n"
      "  their ratio _skip_zero_rows_speedup, state_entropy_s/{24,78}.\n");
}

// FLOP one training pass (forward + parameter-only backward, as the updates run it) executes over blocks of
// `pairs` pairs (padded as the update pads them) of `length`-step segments, summed over `members`.
double training_flops(const nn::MlpSpec& spec, const std::vector<int>& block_pairs, int cap, int length,
                      int members) {
  double flops = 0;
  for (int pairs : block_pairs) {
    const bench::NetFlops f = bench::net_flops(spec, int64_t(2) * detail::padded_pairs(pairs, cap) * length);
    flops += f.forward + f.backward_params;
  }
  return flops * members;
}

}  // namespace

int main(int argc, char** argv) {
  bench::CommonOptions common;
  if (const int exit_code = bench::read_command_line("surf_bench_reward", argc, argv, usage, common); exit_code >= 0)
    return exit_code;
  const std::string& json_path = common.json_path;
  const bool quick = common.quick;
  std::printf("surf_bench_reward: %u hardware threads, bf16 %s, load average (1 min) %s\n",
              std::thread::hardware_concurrency(), nn::cpu_supports_bf16() ? "yes" : "no", load_average().c_str());
  std::vector<Record> records;
  const int obs_dim = 24, action_dim = 6;
  std::vector<nn::Precision> precisions = {nn::Precision::kFp32};
  if (nn::cpu_supports_bf16()) precisions.push_back(nn::Precision::kBf16);
  const int reps = quick ? 3 : 7;
  // The matmul peak of this run (as surf_bench_nn: 4096^3 on all threads, best of a few), the denominator of
  // the fractions below.
  double peak[3] = {0, 0, 0};
  std::printf("matmul peak (oneDNN, 4096^3, %d threads, best of %d)\n", nn::max_threads(), quick ? 2 : 3);
  for (nn::Precision p : precisions) {
    peak[int(p)] = bench::matmul_peak(p, 4096, quick ? 2 : 3);
    std::printf("  %-5s %8.1f GFLOP/s\n", nn::to_string(p).c_str(), peak[int(p)]);
    records.push_back({"matmul_peak_gflops/" + nn::to_string(p), peak[int(p)], "GFLOP/s"});
  }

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
    const double surf_flops =
        training_flops(config.member_spec(), {100}, surf.batch_size, 60, config.members) +
        training_flops(config.member_spec(), {surf.batch_size * surf.mu}, surf.batch_size * surf.mu, 60,
                       config.members);
    const double surf_fraction = surf_flops / surf_s / 1e9 / peak[int(p)];
    std::printf("  SURF step   %-5s %8.3f s   %6.1f GFLOP  %6.1f GFLOP/s  %5.1f%% of peak  (reference fp32 1.85 s)\n",
                name.c_str(), surf_s, surf_flops / 1e9, surf_flops / surf_s / 1e9, 100 * surf_fraction);
    records.push_back({"surf_step_s/" + name, surf_s, "s"});
    if (p == precisions.front()) records.push_back({"surf_step_gflop", surf_flops / 1e9, "GFLOP"});
    records.push_back({"surf_step_peak_fraction/" + name, surf_fraction, "fraction"});
    surf.skip_unconfident_pairs = true;
    const double compact_s =
        median_time(2, reps, [&] { surf_update(ensemble, labelled, &unlabelled, surf, rng); });
    std::printf("  SURF step, no confident pair (compact path) %-5s %8.3f s\n", name.c_str(), compact_s);
    records.push_back({"surf_step_no_confident_s/" + name, compact_s, "s"});
    // reward.skip_zero_gradient_rows against the same step without it, alternated call by call so both see
    // the same load; the full unlabelled path, at tau 0.5 (every pair confident: only the steps outside the
    // crops are skipped, the least the option saves) and at the tau that leaves 84 % of this model's pairs
    // confident (the late rounds of the walker campaign's SURF runs, feedback.csv).
    surf.skip_unconfident_pairs = false;
    for (const double confident : {1.0, 0.84}) {
      surf.tau = confident == 1.0 ? 0.5 : tau_for_confident_fraction(ensemble, unlabelled, 50, 5, confident);
      std::vector<double> plain, skipping;
      for (int r = -1; r < reps; ++r) {
        for (bool skip : {false, true}) {
          surf.skip_zero_gradient_rows = skip;
          const double start = now_s();
          surf_update(ensemble, labelled, &unlabelled, surf, rng);
          if (r >= 0) (skip ? skipping : plain).push_back(now_s() - start);  // r = -1: warm-up
        }
      }
      std::sort(plain.begin(), plain.end());
      std::sort(skipping.begin(), skipping.end());
      const double plain_s = plain[plain.size() / 2], skipping_s = skipping[skipping.size() / 2];
      const std::string tag = confident == 1.0 ? "all_confident" : "confident_84";
      std::printf(
          "  SURF step, %s (tau %.4f), skipping zero-gradient rows %-5s %8.3f s against %.3f s: %.2fx\n",
          tag.c_str(), surf.tau, name.c_str(), skipping_s, plain_s, plain_s / skipping_s);
      records.push_back({"surf_step_" + tag + "_s/" + name, plain_s, "s"});
      records.push_back({"surf_step_" + tag + "_skip_zero_rows_s/" + name, skipping_s, "s"});
      records.push_back(
          {"surf_step_" + tag + "_skip_zero_rows_speedup/" + name, plain_s / skipping_s, "ratio"});
    }
    surf.skip_zero_gradient_rows = false;
    surf.tau = SurfUpdateConfig{}.tau;

    PairStore pebble_store(50, obs_dim + action_dim, 2000, true);
    fill_store(pebble_store, 1000, rng);
    PebbleUpdateConfig pebble;
    pebble.max_epochs = 1;
    pebble.stop_accuracy = 2.0;
    const double epoch_s =
        median_time(1, quick ? 2 : 5, [&] { pebble_update(ensemble, pebble_store, pebble, rng); });
    std::vector<int> pebble_blocks;
    for (int start = 0; start < pebble_store.size(); start += pebble.batch_size)
      pebble_blocks.push_back(std::min<int>(pebble.batch_size, pebble_store.size() - start));
    const double pebble_flops =
        training_flops(config.member_spec(), pebble_blocks, pebble.batch_size, 50, config.members);
    const double pebble_fraction = pebble_flops / epoch_s / 1e9 / peak[int(p)];
    std::printf("  PEBBLE epoch %-5s %8.3f s   %6.1f GFLOP  %6.1f GFLOP/s  %5.1f%% of peak  (reference fp32 3.9 s)\n",
                name.c_str(), epoch_s, pebble_flops / 1e9, pebble_flops / epoch_s / 1e9, 100 * pebble_fraction);
    records.push_back({"pebble_epoch_s/" + name, epoch_s, "s"});
    if (p == precisions.front()) records.push_back({"pebble_epoch_gflop", pebble_flops / 1e9, "GFLOP"});
    records.push_back({"pebble_epoch_peak_fraction/" + name, pebble_fraction, "fraction"});
  }

  // The SURF step's unlabelled-block products alone (61440 rows = 512 pairs x 2 x 60 steps), on all threads
  // as the step runs them: the rate its matmul work could reach at best.
  std::printf("\nSURF unlabelled-block products alone (median GFLOP/s, %% of peak, %d threads)\n", nn::max_threads());
  for (nn::Precision p : precisions) {
    struct Layer {
      const char* name;
      int in, out;
    };
    for (const Layer& layer : {Layer{"hidden", 256, 256}, Layer{"first", obs_dim + action_dim, 256}}) {
      std::printf("  %-5s %-6s 61440x%dx%d:", nn::to_string(p).c_str(), layer.name, layer.in, layer.out);
      for (bench::LayerProduct kind :
           {bench::LayerProduct::kForward, bench::LayerProduct::kWeightGrad, bench::LayerProduct::kInputGrad}) {
        if (kind == bench::LayerProduct::kInputGrad && layer.in < 256) continue;  // never run (data input)
        const double rate = bench::layer_product_rate(p, kind, 61440, layer.in, layer.out, nn::max_threads(),
                                                      quick ? 2 : 4);
        std::printf("  %s %.1f (%.0f%%)", bench::to_string(kind), rate, 100 * rate / peak[int(p)]);
        records.push_back({std::string("layer_product_gflops/surf_") + layer.name + "/" + bench::to_string(kind) +
                               "/" + nn::to_string(p),
                           rate, "GFLOP/s"});
      }
      std::printf("\n");
    }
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
