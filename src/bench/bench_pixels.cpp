// surf_bench_pixels: the DrQ-v2 pixel encoder + trunk on this machine: one update's encoder work at batch 256
// (fp32; bf16 where oneDNN has bf16 convolutions), its GFLOP and fraction of the matmul peak measured in the
// same run, each conv layer's three primitives in both layouts, the random shift, and one full DrQ-v2 agent
// update (encoder + actor + critic + target, surf/rl/drqv2.h) with its GFLOP and fraction of that peak, and
// one SURF-pixel reward iteration (surf/reward/pixel_surf_loss.h) on fewer pairs than the paper's 16 + 16.
// Usage: surf_bench_pixels [--json FILE] [--quick] [--threads N] [--batch N] [--agent-only] [--surf-only]
//        [--surf-pairs N]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sys/resource.h>
#include <ctime>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "bench_timing.h"
#include "bench_args.h"
#include "bench_report.h"
#include "nn/conv_primitives.h"
#include "roofline.h"
#include "surf/nn/adam.h"
#include "surf/nn/drq_encoder.h"
#include "surf/nn/random_shift.h"
#include "surf/nn/threading.h"
#include "surf/nn/trunk.h"
#include "surf/reward/pixel_surf_loss.h"
#include "surf/rl/drqv2.h"

using namespace surf;
using bench::Record;
using nn::ConvLayout;
using nn::Matrix;
using nn::Precision;

namespace {

using bench::cpu_ms;
using bench::now_ms;
using bench::time_it;
using bench::Timing;

// FLOP of the encoder work of one DrQ-v2 update (spec §2 step 1-2): encoder forward on next_obs (no
// gradient) and on obs, the critic trunk forward and backward (weight and input gradients), the encoder
// backward (every conv's weight gradient, the input gradient of all but the first).
struct UpdateFlops {
  double encoder_forward, encoder_backward, trunk_forward, trunk_backward;
  double total() const { return 2 * encoder_forward + encoder_backward + trunk_forward + trunk_backward; }
};

UpdateFlops update_flops(const nn::DrqEncoderSpec& spec, int features, int64_t batch) {
  UpdateFlops f{};
  for (int l = 0; l < spec.layers; ++l) {
    const double layer = 2.0 * static_cast<double>(spec.conv(l).macs_per_sample()) * batch;
    f.encoder_forward += layer;
    f.encoder_backward += l == 0 ? layer : 2 * layer;
  }
  const double linear = 2.0 * static_cast<double>(spec.output_dim()) * features * batch;
  f.trunk_forward = linear;
  f.trunk_backward = 2 * linear;
  return f;
}

// One thread's matmul rate per CPU-second (process CPU time, best of `reps`): unlike the wall-clock peak it
// does not drop when other processes take the core.
double cpu_peak_one_thread(Precision precision, int64_t n, int reps) {
  const int saved = nn::max_threads();
  nn::set_max_threads(1);
  nn::detail::GemmDesc d;
  d.m = d.n = d.k = n;
  d.type = precision == Precision::kBf16 ? nn::detail::DType::kBf16 : nn::detail::DType::kF32;
  nn::detail::Gemm gemm(d);
  nn::set_max_threads(saved);
  const size_t elements = static_cast<size_t>(n * n);
  std::vector<float> a(elements, 0.5f), b(elements, 0.25f), c(elements);
  std::vector<uint16_t> a16(elements), b16(elements);
  nn::detail::to_bf16(a.data(), a16.data(), static_cast<int64_t>(elements));
  nn::detail::to_bf16(b.data(), b16.data(), static_cast<int64_t>(elements));
  const bool bf16 = d.type == nn::detail::DType::kBf16;
  const void* pa = bf16 ? static_cast<const void*>(a16.data()) : a.data();
  const void* pb = bf16 ? static_cast<const void*>(b16.data()) : b.data();
  gemm.run(pa, pb, nullptr, c.data());
  double best = 1e30;
  for (int i = 0; i < reps; ++i) {
    const double start = cpu_ms();
    gemm.run(pa, pb, nullptr, c.data());
    best = std::min(best, cpu_ms() - start);
  }
  return 2.0 * n * n * n / (best * 1e-3) / 1e9;
}

std::vector<uint8_t> random_frames(size_t bytes, Rng& rng) {
  std::vector<uint8_t> v(bytes);
  for (uint8_t& x : v) x = static_cast<uint8_t>(rng.integer(0, 255));
  return v;
}

// One SURF-pixel reward iteration at 84x84 (spec/pixels.md §5-6): 3 members, each its own member step (zero,
// loss on `pairs` labelled + `pairs` unlabelled pairs of 54 steps with crops of [48, 52], one Adam step). The
// paper's minibatch is 16 + 16 pairs; the cost is linear in the pairs (every image goes through the encoder).
void measure_pixel_surf_step(int pairs, int pass_pairs, Precision precision, bool quick,
                             std::vector<Record>& records) {
  reward::PixelRewardConfig config;
  config.action_dim = 6;  // walker
  config.pass_pairs = pass_pairs;
  config.precision = precision;  // pixels.reward_precision
  reward::PixelRewardModel model(config, 5);
  const int length = 54, h = 50;
  Rng data(6);
  auto segment_pairs = [&] {
    reward::PixelSegmentPairs out;
    out.pairs = pairs;
    out.length = length;
    const size_t bytes = static_cast<size_t>(config.encoder.input_size()) * pairs * length;
    out.first_stacks = random_frames(bytes, data);
    out.second_stacks = random_frames(bytes, data);
    out.first_actions = Matrix::Random(static_cast<int64_t>(pairs) * length, config.action_dim);
    out.second_actions = Matrix::Random(static_cast<int64_t>(pairs) * length, config.action_dim);
    for (int p = 0; p < pairs; ++p) out.labels.push_back(p % 2);
    return out;
  };
  reward::PixelSurfBatch batch;
  batch.labelled = segment_pairs();
  batch.unlabelled = segment_pairs();
  reward::CropConfig crop;
  crop.segment_length = length;
  crop.base_length = h;
  crop.crop_range = 2;
  reward::PixelSurfLossConfig loss;
  loss.label_steps = h;
  const Timing t = time_it(1, quick ? 2 : 3, [&] {
    for (int m = 0; m < config.members; ++m) {
      batch.labelled_crops = reward::sample_crop_masks(pairs, crop, data);
      batch.unlabelled_crops = reward::sample_crop_masks(pairs, crop, data);
      model.zero_grad();
      reward::pixel_surf_member_loss(model, m, batch, loss);
      model.adam_step();
    }
  });
  const int images = config.members * 4 * pairs * length;
  const std::string name = nn::to_string(precision);
  std::printf("\n== one SURF-pixel reward iteration, %s, 84x84, %d members x (%d labelled + %d unlabelled pairs "
              "of %d steps) = %d images\n  %.2f s (best %.2f, cpu %.2f), %.2f ms per image; the paper's 16 + 16 "
              "pairs would be %.0fx this\n",
              name.c_str(), config.members, pairs, pairs, length, images, t.median / 1e3, t.best / 1e3, t.cpu_median / 1e3,
              t.median / images, 16.0 / pairs);
  // The process's peak resident memory so far: with --surf-only, the model's activations dominate it.
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  const double peak_mb = static_cast<double>(usage.ru_maxrss) / 1024.0;
  std::printf("  passes of %d pairs: peak resident memory of the process %.0f MB\n", pass_pairs, peak_mb);
  const std::string suffix = name + "/p" + std::to_string(pairs);
  records.push_back({"pixel_surf_peak_rss_mb/" + suffix + "/pass" + std::to_string(pass_pairs), peak_mb, "MB"});
  records.push_back({"pixel_surf_step_s/" + suffix, t.median / 1e3, "s"});
  records.push_back({"pixel_reward_step_s/" + suffix, t.median / 1e3, "s"});  // issue 21's name for the same figure
  records.push_back({"pixel_surf_step_cpu_s/" + suffix, t.cpu_median / 1e3, "s"});
  records.push_back({"pixel_surf_image_ms/" + name, t.median / images, "ms"});
}

void usage() {
  std::printf(
      "usage: surf_bench_pixels [--json FILE] [--quick] [--threads N] [--batch N] [--agent-only]\n"
      "  Measures the DrQ-v2 encoder (9x84x84 -> 4 convs -> 39200) + trunk (-> LayerNorm -> tanh, 50) on this\n"
      "  machine: the oneDNN matmul peak (as surf_bench_nn), each conv layer's forward / backward-data /\n"
      "  backward-weights in the plain (NCHW) and blocked layouts, one update's encoder work (2 forwards, trunk\n"
      "  forward + backward, encoder backward, Adam) per layout and precision with its GFLOP and fraction of\n"
      "  the peak, the same on one thread, and the random shift. --batch (default 256, DrQ-v2's) sets the\n"
      "  batch; --quick fewer repetitions; --threads N caps threads per product. Then one full DrQ-v2 agent\n"
      "  update (fp32, and bf16 where the CPU has it; walker's action dim 6) against the same precision's peak;\n"
      "  --agent-only measures the peaks and those updates alone. Then one SURF-pixel reward iteration (3 members, --surf-pairs N labelled + N unlabelled\n"
      "  pairs of 54 steps, default 2; 0 skips it; fp32 and bf16 as pixels.reward_precision) in forward/backward passes of --pass-pairs N pairs (default 1,\n"
      "  as pixels.reward_pass_pairs), with the process's peak resident memory; --surf-only measures the peak and\n"
      "  that iteration alone.\n");
}

}  // namespace

int main(int argc, char** argv) {
  int64_t batch = 256;
  bool agent_only = false, surf_only = false;
  int surf_pairs = 2, pass_pairs = 1;
  bench::CommonOptions common;
  auto own_options = [&](bench::ArgReader& a) {
    if (a.is("--agent-only"))
      agent_only = true;
    else if (a.is("--surf-only"))
      surf_only = true;
    else if (a.is("--surf-pairs"))
      surf_pairs = static_cast<int>(a.positive());
    else if (a.is("--pass-pairs"))
      pass_pairs = static_cast<int>(a.positive());
    else if (a.is("--batch"))
      batch = a.positive();
    else
      return false;
    return true;
  };
  const int exit_code =
      bench::read_command_line("surf_bench_pixels", argc, argv, usage, common, nn::set_max_threads, own_options);
  if (exit_code >= 0) return exit_code;
  const std::string& json_path = common.json_path;
  const bool quick = common.quick;
  const bool bf16 = nn::cpu_supports_bf16() && nn::detail::bf16_convolution_supported();
  std::vector<Record> records;
  std::printf("surf_bench_pixels: %u hardware threads, nn threads %d, batch %ld, load average (1 min) %s\n",
              std::thread::hardware_concurrency(), nn::max_threads(), static_cast<long>(batch),
              bench::load_average().c_str());
  std::printf("bf16: cpu_supports_bf16 %s, oneDNN bf16 convolution %s\n", nn::cpu_supports_bf16() ? "yes" : "no",
              nn::detail::bf16_convolution_supported() ? "yes" : "no (oneDNN 2.6 has none below AVX-512)");
  const char* wait_policy = std::getenv("OMP_WAIT_POLICY");
  if (!wait_policy || std::string(wait_policy) != "passive") {
    std::printf("note: OMP_WAIT_POLICY is not 'passive' (scripts/bench sets it; see docs/nn.md)\n");
  }
  std::vector<Precision> precisions = {Precision::kFp32};
  if (bf16) precisions.push_back(Precision::kBf16);
  records.push_back({"drqv2_encoder_bf16_available", bf16 ? 1.0 : 0.0, "bool"});

  std::printf("\n== matmul peak (oneDNN, as surf_bench_nn)\n");
  double peak[3] = {0, 0, 0}, cpu_peak[3] = {0, 0, 0};
  const int threads = nn::max_threads();
  for (Precision p : precisions) {
    const int i = static_cast<int>(p);
    peak[i] = bench::matmul_peak(p, 4096, quick ? 2 : 4);
    records.push_back({"matmul_peak_gflops/" + nn::to_string(p), peak[i], "GFLOP/s"});
    nn::set_max_threads(1);
    const double single = bench::matmul_peak(p, 2048, quick ? 2 : 3);
    nn::set_max_threads(threads);
    records.push_back({"matmul_peak_gflops_1thread/" + nn::to_string(p), single, "GFLOP/s"});
    std::printf("  %-5s %8.1f GFLOP/s all threads, %8.1f on one\n", nn::to_string(p).c_str(), peak[i], single);
    peak[i] = std::max(peak[i], single);  // another process on a core can push the all-thread figure below
    cpu_peak[i] = cpu_peak_one_thread(p, 2048, quick ? 2 : 3);
    records.push_back({"matmul_peak_gflops_per_cpu_s/" + nn::to_string(p), cpu_peak[i], "GFLOP/cpu-s"});
    std::printf("  %-5s %8.1f GFLOP per CPU-second on one thread (2048^3, process CPU time)\n",
                nn::to_string(p).c_str(), cpu_peak[i]);
  }

  auto finish = [&] {
    std::printf("\nload average (1 min) at the end: %s\n", bench::load_average().c_str());
    if (!json_path.empty()) {
      try {
        bench::write_json(json_path, records);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "surf_bench_pixels: %s\n", e.what());
        return 1;
      }
    }
    return 0;
  };

  if (surf_only) {
    for (Precision p : precisions) measure_pixel_surf_step(surf_pairs, pass_pairs, p, quick, records);
    return finish();
  }
  // One full agent update: shifts, encoder on next_obs and obs, target, critic + encoder step, actor step,
  // Polyak; in fp32 and, where the CPU has it, bf16 (against that precision's peak). The batch is random data:
  // the arithmetic does not depend on it.
  for (Precision p : precisions) {
    rl::DrqV2Config config;
    config.action_dim = 6;
    config.batch = static_cast<int>(batch);
    config.precision = p;
    rl::DrqV2Agent agent(config, 1);
    rl::FrameBatch fb;
    fb.size = static_cast<int>(batch);
    Rng data(4);
    const size_t bytes = static_cast<size_t>(config.encoder.input_size() * batch);
    fb.obs = random_frames(bytes, data);
    fb.next_obs = random_frames(bytes, data);
    fb.action.resize(batch, config.action_dim);
    for (int64_t i = 0; i < fb.action.size(); ++i) fb.action.data()[i] = static_cast<float>(data.uniform(-1, 1));
    fb.reward.resize(batch, 1);
    for (int64_t i = 0; i < batch; ++i) fb.reward(i, 0) = static_cast<float>(data.normal());
    fb.discount = Matrix::Constant(batch, 1, 0.99f);
    const double flop = agent.update_flop(batch);
    double phase[4] = {0, 0, 0, 0};  // encode (shifts + 2 encoder forwards + target), critic, actor, polyak
    int calls = 0, counted = 0;
    int64_t step = 0;
    const Timing u = time_it(1, quick ? 3 : 5, [&] {
      const rl::DrqV2UpdateStats s = agent.update(fb, step);
      step += config.update_every;
      if (++calls > 1) {  // the first call is the warm-up
        phase[0] += s.ms_encode, phase[1] += s.ms_critic, phase[2] += s.ms_actor, phase[3] += s.ms_polyak;
        ++counted;
      }
    });
    for (double& x : phase) x /= std::max(1, counted);
    const int i = static_cast<int>(p);
    const std::string name = nn::to_string(p);
    const double fraction = flop / (u.median * 1e-3) / 1e9 / peak[i];
    const double cpu_fraction = flop / (u.cpu_median * 1e-3) / 1e9 / cpu_peak[i];
    std::printf("\n== one DrQ-v2 agent update, batch %ld, %s, %d thr: %.1f GFLOP\n"
                "  %8.1f ms (best %.1f, cpu %.1f)  %5.1f%% of peak, %5.1f%% per cpu-s"
                "  [shift + encode + target %.1f / critic + encoder step %.1f / actor %.1f / polyak %.1f ms]\n",
                static_cast<long>(batch), name.c_str(), threads, flop / 1e9, u.median, u.best, u.cpu_median,
                100 * fraction, 100 * cpu_fraction, phase[0], phase[1], phase[2], phase[3]);
    if (p == Precision::kFp32) records.push_back({"drqv2_update_gflop", flop / 1e9, "GFLOP"});
    records.push_back({"drqv2_update_ms/" + name, u.median, "ms"});
    records.push_back({"drqv2_update_cpu_ms/" + name, u.cpu_median, "ms"});
    records.push_back({"drqv2_update_peak_fraction/" + name, fraction, "fraction"});
    records.push_back({"drqv2_update_cpu_fraction/" + name, cpu_fraction, "fraction"});
  }
  if (surf_pairs > 0 && !agent_only)
    for (Precision p : precisions) measure_pixel_surf_step(surf_pairs, pass_pairs, p, quick, records);
  if (agent_only) return finish();

  const nn::DrqEncoderSpec spec;
  const int features = 50;
  std::printf("\n== conv layers alone, NCHW in and out (blocked: with its reorders), batch %ld (median ms and"
              " GFLOP/s; fwd / bwd_data / bwd_weights)\n",
              static_cast<long>(batch));
  for (Precision p : precisions) {
    const nn::detail::DType type = p == Precision::kBf16 ? nn::detail::DType::kBf16 : nn::detail::DType::kF32;
    for (ConvLayout layout : {ConvLayout::kPlain, ConvLayout::kBlocked, ConvLayout::kChannelsLast}) {
      for (int l = 0; l < spec.layers; ++l) {
        const nn::Conv2dSpec c = spec.conv(l);
        if (layout == ConvLayout::kChannelsLast && l > 1) break;  // NHWC matters for the first conv only
        nn::detail::ConvShape shape;
        shape.batch = batch, shape.in_channels = c.in_channels, shape.out_channels = c.out_channels;
        shape.height = c.height, shape.width = c.width, shape.kernel = c.kernel, shape.stride = c.stride;
        nn::detail::ConvPrimitives prim(shape, type, true, layout, l > 0, 0);
        const size_t elem = type == nn::detail::DType::kBf16 ? 2 : 4;
        std::vector<char> src(static_cast<size_t>(batch * c.input_size()) * elem, 0);
        std::vector<char> weights(static_cast<size_t>(c.num_parameters()) * elem, 0);
        std::vector<char> diff_dst(static_cast<size_t>(batch * c.output_size()) * elem, 0);
        std::vector<float> bias(c.out_channels, 0.1f), dst(static_cast<size_t>(batch * c.output_size()));
        std::vector<float> diff_src(static_cast<size_t>(batch * c.input_size()));
        std::vector<float> diff_w(static_cast<size_t>(c.num_parameters())), diff_b(c.out_channels);
        const int reps = quick ? 3 : 5;
        const double flops = 2.0 * static_cast<double>(c.macs_per_sample()) * batch;
        const Timing f = time_it(1, reps, [&] { prim.forward(src.data(), weights.data(), bias.data(), dst.data()); });
        Timing d{0, 0, 0};
        if (l > 0) {
          d = time_it(1, reps, [&] { prim.backward_data(diff_dst.data(), weights.data(), diff_src.data()); });
        }
        const Timing w = time_it(1, reps, [&] { prim.backward_weights(diff_dst.data(), diff_w.data(), diff_b.data()); });
        std::printf("  %-5s %-13s conv%d %-28s %7.1f / %7.1f / %7.1f ms  %6.1f / %6.1f / %6.1f GFLOP/s  [%s, %d thr]\n",
                    nn::to_string(p).c_str(), nn::to_string(layout).c_str(), l, c.describe().c_str(), f.median,
                    d.median, w.median, flops / f.median / 1e6, l > 0 ? flops / d.median / 1e6 : 0.0,
                    flops / w.median / 1e6, prim.kernels().c_str(), prim.threads());
        const std::string suffix = "conv" + std::to_string(l) + "/" + nn::to_string(layout) + "/" + nn::to_string(p);
        records.push_back({"conv_forward_ms/" + suffix, f.median, "ms"});
        if (l > 0) records.push_back({"conv_backward_data_ms/" + suffix, d.median, "ms"});
        records.push_back({"conv_backward_weights_ms/" + suffix, w.median, "ms"});
      }
    }
  }

  const UpdateFlops uf = update_flops(spec, features, batch);
  std::printf("\n== encoder work of one DrQ-v2 update, batch %ld: %.1f GFLOP (encoder fwd %.1f x2, bwd %.1f;"
              " trunk fwd %.2f, bwd %.2f)\n",
              static_cast<long>(batch), uf.total() / 1e9, uf.encoder_forward / 1e9, uf.encoder_backward / 1e9,
              uf.trunk_forward / 1e9, uf.trunk_backward / 1e9);
  records.push_back({"drqv2_encoder_update_gflop", uf.total() / 1e9, "GFLOP"});
  Rng data_rng(1);
  const size_t stack = static_cast<size_t>(spec.input_size());
  const std::vector<uint8_t> obs = random_frames(stack * batch, data_rng);
  const std::vector<uint8_t> next_obs = random_frames(stack * batch, data_rng);
  Matrix grad_features(batch, features);
  for (int64_t i = 0; i < grad_features.size(); ++i) grad_features.data()[i] = 1e-3f * static_cast<float>(i % 7 - 3);
  struct Variant {
    const char* name;
    ConvLayout layout;
    bool first_nhwc;
  };
  // The default (blocked, chained), the chain with the first conv on NHWC, and plain NCHW.
  const Variant variants[] = {{"blocked", ConvLayout::kBlocked, false},
                              {"blocked_first_nhwc", ConvLayout::kBlocked, true},
                              {"plain", ConvLayout::kPlain, false}};
  for (Precision p : precisions) {
    for (const Variant& v : variants) {
      const ConvLayout layout = v.layout;
      for (int t : {threads, 1}) {
        nn::set_max_threads(t);
        Rng rng(2);
        nn::DrqEncoder encoder(spec, rng, p, layout, v.first_nhwc);
        nn::Trunk trunk(static_cast<int>(spec.output_dim()), features, rng, p);
        std::vector<nn::Parameter*> params = encoder.parameters();
        for (nn::Parameter* q : trunk.parameters()) params.push_back(q);
        nn::AdamConfig adam_config;
        adam_config.lr = 1e-4f;
        nn::Adam adam(params, adam_config);
        double phase[4] = {0, 0, 0, 0};  // encoder forwards, trunk, encoder backward, adam
        int counted = 0, calls = 0;
        const int reps = quick ? 3 : (t == 1 ? 3 : 7);
        const Timing u = time_it(1, reps, [&] {
          double mark = now_ms();
          encoder.forward(next_obs, batch);  // the target's h' (no gradient), then obs
          const Matrix& h = encoder.forward(obs, batch);
          const double t_fwd = now_ms();
          trunk.forward(h);
          const Matrix& g = trunk.backward(grad_features);
          const double t_trunk = now_ms();
          encoder.backward(g);
          const double t_bwd = now_ms();
          adam.step();
          adam.zero_grad();
          const double t_adam = now_ms();
          if (++calls > 1) {  // the first call is the warm-up
            phase[0] += t_fwd - mark, phase[1] += t_trunk - t_fwd, phase[2] += t_bwd - t_trunk, phase[3] += t_adam - t_bwd;
            ++counted;
          }
        });
        for (double& x : phase) x /= counted;
        const int i = static_cast<int>(p);
        const double fraction = uf.total() / (u.median * 1e-3) / 1e9 / peak[i];
        // Load-robust companion: FLOP per CPU-second against one core's peak per CPU-second (time another
        // process takes from us is not counted; OpenMP waiting is, so it still shows bad threading).
        const double cpu_fraction = uf.total() / (u.cpu_median * 1e-3) / 1e9 / cpu_peak[i];
        std::printf("  %-5s %-21s %d thr: %8.1f ms (best %7.1f, cpu %7.1f)  %5.1f%% of peak, %5.1f%% per cpu-s"
                    "  [enc fwd x2 %.1f / trunk %.1f / enc bwd %.1f / adam %.1f ms]\n",
                    nn::to_string(p).c_str(), v.name, t, u.median, u.best, u.cpu_median,
                    100 * fraction, 100 * cpu_fraction, phase[0], phase[1], phase[2], phase[3]);
        const std::string suffix = std::string(v.name) + "/" + std::to_string(t) + "t/" + nn::to_string(p);
        records.push_back({"drqv2_encoder_update_ms/" + suffix, u.median, "ms"});
        records.push_back({"drqv2_encoder_update_cpu_ms/" + suffix, u.cpu_median, "ms"});
        records.push_back({"drqv2_encoder_peak_fraction/" + suffix, fraction, "fraction"});
        records.push_back({"drqv2_encoder_cpu_fraction/" + suffix, cpu_fraction, "fraction"});
        // The headline records: the default layout on all threads.
        if (layout == ConvLayout::kBlocked && !v.first_nhwc && t == threads) {
          records.push_back({"drqv2_encoder_update_ms/" + nn::to_string(p), u.median, "ms"});
          records.push_back({"drqv2_encoder_peak_fraction/" + nn::to_string(p), fraction, "fraction"});
          records.push_back({"drqv2_encoder_cpu_fraction/" + nn::to_string(p), cpu_fraction, "fraction"});
        }
        if (t == 1) break;
      }
      nn::set_max_threads(threads);
    }
  }

  // The first conv on NHWC against padded blocks, alternated update by update so both see the same load.
  {
    nn::set_max_threads(threads);
    Rng rng_a(2), rng_b(2);
    nn::DrqEncoder a(spec, rng_a, Precision::kFp32, ConvLayout::kBlocked, true);
    nn::DrqEncoder b(spec, rng_b, Precision::kFp32, ConvLayout::kBlocked, false);
    auto step = [&](nn::DrqEncoder& e) {
      e.forward(next_obs, batch);
      e.forward(obs, batch);
      e.backward(Matrix::Constant(batch, spec.output_dim(), 1e-4f));
    };
    std::vector<double> ta, tb, ca, cb;
    const int reps = quick ? 4 : 8;
    for (int i = 0; i < reps + 1; ++i) {
      double start = now_ms(), cpu = cpu_ms();
      step(a);
      if (i > 0) ta.push_back(now_ms() - start), ca.push_back(cpu_ms() - cpu);
      start = now_ms(), cpu = cpu_ms();
      step(b);
      if (i > 0) tb.push_back(now_ms() - start), cb.push_back(cpu_ms() - cpu);
    }
    for (auto* v : {&ta, &tb, &ca, &cb}) std::sort(v->begin(), v->end());
    const size_t m = ta.size() / 2;
    std::printf("\n== encoder only (2 forwards + backward), interleaved, %d thr: first conv NHWC %.1f ms (cpu %.1f),"
                " first conv blocked %.1f ms (cpu %.1f)\n",
                threads, ta[m], ca[m], tb[m], cb[m]);
    records.push_back({"drqv2_encoder_interleaved_ms/first_nhwc/fp32", ta[m], "ms"});
    records.push_back({"drqv2_encoder_interleaved_ms/first_blocked/fp32", tb[m], "ms"});
    records.push_back({"drqv2_encoder_interleaved_cpu_ms/first_nhwc/fp32", ca[m], "ms"});
    records.push_back({"drqv2_encoder_interleaved_cpu_ms/first_blocked/fp32", cb[m], "ms"});
  }

  std::printf("\n== random shift (pad 4), batch %ld uint8 9x84x84\n", static_cast<long>(batch));
  {
    std::vector<uint8_t> out(obs.size());
    Rng rng(3);
    const nn::ShiftShape shape{batch, spec.channels, spec.height, spec.width};
    const Timing s = time_it(2, quick ? 5 : 20, [&] { nn::random_shift(obs.data(), out.data(), shape, 4, rng); });
    std::printf("  %.2f ms (best %.2f)\n", s.median, s.best);
    records.push_back({"random_shift_ms/b" + std::to_string(batch), s.median, "ms"});
  }
  return finish();
}
