// surf_bench_nn: matmul peak, MLP training-step throughput and SAC update time, fp32 and bf16.
// Usage: surf_bench_nn [--json FILE] [--quick] [--threads N]
#include "bench_timing.h"
#include "bench_args.h"
#include "bench_report.h"
#include "roofline.h"
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "nn/gemm.h"
#include "rl/sac_overlapped_update.h"
#include "surf/nn/adam.h"
#include "surf/nn/mlp.h"
#include "surf/nn/threading.h"
#include "surf/rl/sac.h"

using namespace surf;
using nn::Matrix;
using nn::Precision;

namespace {

using bench::Record;

using bench::cpu_ms;
using bench::now_ms;
using bench::time_it;
using bench::Timing;

using bench::load_average;

using bench::matmul_peak;
using bench::net_flops;
using bench::NetFlops;

nn::MlpSpec sac_net(const rl::SacConfig& c, int in, int out) {
  nn::MlpSpec s;
  s.input_dim = in;
  s.hidden = c.hidden;
  s.output_dim = out;
  return s;
}

// Executed FLOP of one SAC update (§7.3) as this implementation runs it, and the PyTorch-equivalent count
// (full backward through the critic in the actor loss).
std::pair<double, double> sac_flops(const rl::SacConfig& c) {
  const NetFlops a = net_flops(sac_net(c, c.obs_dim, 2 * c.action_dim), c.batch_size);
  const NetFlops q = net_flops(sac_net(c, c.obs_dim + c.action_dim, 1), c.batch_size);
  const double target = a.forward + 2 * q.forward;
  const double critic = 2 * (q.forward + q.backward_params);
  const double actor = a.forward + 2 * (q.forward + q.backward_input) + a.backward_params;
  const double torch_actor = a.forward + 2 * (q.forward + q.backward_all) + a.backward_params;
  return {target + critic + actor, target + critic + torch_actor};
}

rl::Batch random_batch(const rl::SacConfig& c, Rng& rng) {
  rl::Batch b;
  auto fill = [&](Matrix& m, int64_t rows, int64_t cols, double lo, double hi) {
    m.resize(rows, cols);
    for (int64_t i = 0; i < m.size(); ++i) m.data()[i] = static_cast<float>(rng.uniform(lo, hi));
  };
  fill(b.obs, c.batch_size, c.obs_dim, -1, 1);
  fill(b.action, c.batch_size, c.action_dim, -1, 1);
  fill(b.reward, c.batch_size, 1, -1, 1);
  fill(b.next_obs, c.batch_size, c.obs_dim, -1, 1);
  b.not_done = Matrix::Ones(c.batch_size, 1);
  b.not_done_no_max = Matrix::Ones(c.batch_size, 1);
  return b;
}

void usage() {
  std::printf(
      "usage: surf_bench_nn [--json FILE] [--quick] [--threads N]\n"
      "  Measures on this machine: the oneDNN matmul peak (4096^3, best of several) in fp32 and bf16, one "
      "MLP\n"
      "  forward+backward+Adam step, one SAC update for the DMControl / Meta-world / small / fast "
      "configurations,\n"
      "  each with its fraction of the measured peak, and each configuration's hidden-layer products\n"
      "  alone. --json writes the figures as a list of\n"
      "  {\"name\", \"value\", \"unit\"} records. --quick uses fewer repetitions (noisier). --threads N caps "
      "the\n"
      "  threads per product (default: SURF_NN_THREADS or all hardware threads).\n");
}

}  // namespace

int main(int argc, char** argv) {
  bench::CommonOptions common;
  if (const int exit_code = bench::read_command_line("surf_bench_nn", argc, argv, usage, common, nn::set_max_threads);
      exit_code >= 0)
    return exit_code;
  const std::string& json_path = common.json_path;
  const bool quick = common.quick;
  const bool bf16 = nn::cpu_supports_bf16();
  std::vector<Record> records;
  std::printf(
      "surf_bench_nn: %u hardware threads, nn threads %d (products under %.0f MFLOP on 1), bf16 %s, "
      "load average (1 min) %s\n",
      std::thread::hardware_concurrency(), nn::max_threads(), nn::parallel_min_flops() / 1e6,
      bf16 ? "yes" : "no", load_average().c_str());
  std::printf(
      "Wall times are noisy when other processes use the cores: compare within one run, and see the\n"
      "load average; 'cpu' is the process CPU time (all threads).\n");
  const char* wait_policy = std::getenv("OMP_WAIT_POLICY");
  if (!wait_policy || std::string(wait_policy) != "passive") {
    std::printf(
        "note: OMP_WAIT_POLICY is not 'passive': idle OpenMP workers spin between products, which on a\n"
        "busy 2-core machine slows the 2-thread products (see docs/nn.md)\n");
  }
  std::vector<Precision> precisions = {Precision::kFp32};
  if (bf16) precisions.push_back(Precision::kBf16);

  std::printf("\n== matmul peak (oneDNN, best of %d)\n", quick ? 2 : 4);
  double peak[3] = {0, 0, 0};
  for (Precision p : precisions) {
    peak[static_cast<int>(p)] = matmul_peak(p, 4096, quick ? 2 : 4);
    std::printf("  %-5s %8.1f GFLOP/s\n", nn::to_string(p).c_str(), peak[static_cast<int>(p)]);
    records.push_back({"matmul_peak_gflops/" + nn::to_string(p), peak[static_cast<int>(p)], "GFLOP/s"});
  }
  // One thread: the reference for the products that run single-threaded (see threading.h).
  const int threads = nn::max_threads();
  nn::set_max_threads(1);
  for (Precision p : precisions) {
    const double single = matmul_peak(p, 2048, quick ? 2 : 3);
    std::printf("  %-5s %8.1f GFLOP/s on one thread (2048^3)\n", nn::to_string(p).c_str(), single);
    records.push_back({"matmul_peak_gflops_1thread/" + nn::to_string(p), single, "GFLOP/s"});
    // Another process on the second core can make the all-thread figure lower than the one-thread one; the
    // peak the fractions below divide by is the higher of the two.
    if (single > peak[static_cast<int>(p)]) {
      std::printf("  %-5s all-thread peak below the one-thread peak (cores busy?): using %.1f GFLOP/s\n",
                  nn::to_string(p).c_str(), single);
      peak[static_cast<int>(p)] = single;
      records.push_back({"matmul_peak_gflops_used/" + nn::to_string(p), single, "GFLOP/s"});
    }
  }
  nn::set_max_threads(threads);

  std::printf("\n== MLP forward + backward + Adam step (median)\n");
  struct Shape {
    const char* name;
    std::vector<int> hidden;
    int batch;
  };
  const Shape shapes[] = {{"30-256-256-1_b256", {256, 256}, 256},
                          {"30-1024-1024-1_b1024", {1024, 1024}, 1024}};
  for (const Shape& shape : shapes) {
    for (Precision p : precisions) {
      nn::MlpSpec spec;
      spec.input_dim = 30;
      spec.hidden = shape.hidden;
      spec.output_dim = 1;
      Rng rng(1);
      nn::Mlp net(spec, rng, p);
      nn::Adam adam(net.parameters(), nn::AdamConfig{});
      Matrix x = Matrix::Random(shape.batch, 30), g = Matrix::Random(shape.batch, 1);
      const Timing t = time_it(3, quick ? 10 : 30, [&] {
        adam.zero_grad();
        net.forward(x);
        net.backward(g, nn::GradMode::kParamsOnly);
        adam.step();
      });
      const NetFlops f = net_flops(spec, shape.batch);
      const double gflops = (f.forward + f.backward_all) / (t.median * 1e-3) / 1e9;
      std::printf("  %-22s %-5s %8.3f ms (cpu %8.3f) %8.1f GFLOP/s (%4.1f%% of peak)\n", shape.name,
                  nn::to_string(p).c_str(), t.median, t.cpu_median, gflops,
                  100 * gflops / peak[static_cast<int>(p)]);
      records.push_back({std::string("mlp_step_ms/") + shape.name + "/" + nn::to_string(p), t.median, "ms"});
      records.push_back(
          {std::string("mlp_step_cpu_ms/") + shape.name + "/" + nn::to_string(p), t.cpu_median, "ms"});
      records.push_back(
          {std::string("mlp_step_gflops/") + shape.name + "/" + nn::to_string(p), gflops, "GFLOP/s"});
    }
  }

  std::printf("\n== SAC update (median; phases: target / critic / actor+alpha / polyak, ms)\n");
  struct SacCase {
    const char* name;
    rl::SacConfig config;
    int reps;
  };
  rl::SacConfig fast = rl::SacConfig::small(24, 6);
  fast.batch_size = 512;  // the experiment's fast preset (launch/config/experiment.yaml): 2x256, batch 512
  const SacCase cases[] = {{"dmc", rl::SacConfig::dmcontrol(24, 6), quick ? 5 : 15},
                           {"mw", rl::SacConfig::metaworld(39, 4), quick ? 10 : 40},
                           {"small", rl::SacConfig::small(24, 6), quick ? 30 : 150},
                           {"fast", fast, quick ? 20 : 80}};
  for (const SacCase& sc : cases) {
    for (Precision p : precisions) {
      rl::SacConfig c = sc.config;
      c.precision = p;
      rl::Sac agent(c, 1);
      Rng rng(2);
      const rl::Batch batch = random_batch(c, rng);
      int64_t step = 0;
      double phases[4] = {0, 0, 0, 0};
      int counted = 0;
      const Timing t = time_it(3, sc.reps, [&] {
        const rl::SacUpdateStats s = agent.update_on_batch(batch, ++step);
        if (step > 3) {
          phases[0] += s.ms_target, phases[1] += s.ms_critic, phases[2] += s.ms_actor,
              phases[3] += s.ms_polyak;
          ++counted;
        }
      });
      const auto [flops, torch_flops] = sac_flops(c);
      const double fraction = flops / (t.median * 1e-3) / 1e9 / peak[static_cast<int>(p)];
      std::printf(
          "  %-5s %-5s %8.2f ms (best %7.2f, cpu %7.2f)  %5.1f%% of peak  %5.2f GFLOP (%5.2f PyTorch-eq.)"
          "  [%.2f / %.2f / %.2f / %.2f]\n",
          sc.name, nn::to_string(p).c_str(), t.median, t.best, t.cpu_median, 100 * fraction, flops / 1e9,
          torch_flops / 1e9, phases[0] / counted, phases[1] / counted, phases[2] / counted,
          phases[3] / counted);
      const std::string suffix = std::string(sc.name) + "/" + nn::to_string(p);
      records.push_back({"sac_update_ms/" + suffix, t.median, "ms"});
      records.push_back({"sac_update_peak_fraction/" + suffix, fraction, "fraction"});
      records.push_back({"sac_update_best_ms/" + suffix, t.best, "ms"});
      records.push_back({"sac_update_cpu_ms/" + suffix, t.cpu_median, "ms"});
      records.push_back({"sac_update_gflop/" + suffix, flops / 1e9, "GFLOP"});
      const char* phase_names[4] = {"target", "critic", "actor", "polyak"};
      for (int i = 0; i < 4; ++i) {
        records.push_back({"sac_phase_ms/" + suffix + "/" + phase_names[i], phases[i] / counted, "ms"});
      }
      if (rl::detail::overlapped_update_applies(c)) {
        // The two-thread schedule against the sequential one, alternating update by update so both see the
        // same machine load.
        rl::SacConfig sequential_config = c;
        sequential_config.parallel_critics = false;
        rl::Sac sequential(sequential_config, 1);
        int64_t step_a = 0, step_b = 0;
        std::vector<double> overlapped_ms, sequential_ms;
        for (int i = 0; i < sc.reps + 3; ++i) {
          double start = now_ms();
          agent.update_on_batch(batch, ++step_a);
          if (i >= 3) overlapped_ms.push_back(now_ms() - start);
          start = now_ms();
          sequential.update_on_batch(batch, ++step_b);
          if (i >= 3) sequential_ms.push_back(now_ms() - start);
        }
        std::sort(overlapped_ms.begin(), overlapped_ms.end());
        std::sort(sequential_ms.begin(), sequential_ms.end());
        const double a = overlapped_ms[overlapped_ms.size() / 2], b = sequential_ms[sequential_ms.size() / 2];
        std::printf("  %-5s %-5s interleaved: two-thread schedule %.2f ms (best %.2f), sequential %.2f ms"
                    " (best %.2f)\n",
                    sc.name, nn::to_string(p).c_str(), a, overlapped_ms.front(), b, sequential_ms.front());
        records.push_back({"sac_update_interleaved_ms/" + suffix + "/overlapped", a, "ms"});
        records.push_back({"sac_update_interleaved_ms/" + suffix + "/sequential", b, "ms"});
      }
    }
  }
  // Each configuration's hidden-layer products alone, on one thread and on all: what the update's products
  // could reach at best (the small configurations run every product on one thread, two at a time).
  std::printf("\n== hidden-layer products alone (median GFLOP/s, %% of the all-thread peak)\n");
  for (const SacCase& sc : cases) {
    const rl::SacConfig& c = sc.config;
    const int64_t width = c.hidden.front();
    for (Precision p : precisions) {
      std::printf("  %-5s %-5s %ldx%ldx%ld:", sc.name, nn::to_string(p).c_str(), static_cast<long>(c.batch_size),
                  static_cast<long>(width), static_cast<long>(width));
      for (bench::LayerProduct kind :
           {bench::LayerProduct::kForward, bench::LayerProduct::kWeightGrad, bench::LayerProduct::kInputGrad}) {
        for (int t : {1, threads}) {
          const double rate =
              bench::layer_product_rate(p, kind, c.batch_size, width, width, t, quick ? 3 : 7);
          std::printf("  %s/%dt %.1f (%.0f%%)", bench::to_string(kind), t, rate,
                      100 * rate / peak[static_cast<int>(p)]);
          records.push_back({std::string("layer_product_gflops/") + sc.name + "/" + bench::to_string(kind) + "/" +
                                 std::to_string(t) + "t/" + nn::to_string(p),
                             rate, "GFLOP/s"});
          if (threads == 1) break;
        }
      }
      std::printf("\n");
    }
  }
  std::printf("\nload average (1 min) at the end: %s\n", load_average().c_str());

  if (!json_path.empty()) {
    try {
      bench::write_json(json_path, records);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "%s: %s\n", "surf_bench_nn", e.what());
      return 1;
    }
  }
  return 0;
}
