// With every beyond-SURF option off (QPA pool/augmentation/schedule/hybrid replay, RUNE), a seeded fp32 smoke
// run of pebble and of surf is byte-identical to the code before those options existed (base commit f60aa00).
//
// How the expected hashes were obtained: `git archive f60aa00 src launch` into a separate folder, this test file
// copied into its src/test/, built there (Release, the same flags) and run; the hashes it printed are the
// constants below. A change of them means the default run changed: it must not, unless on purpose (then
// rebuild the base and re-record, saying why in the commit).
//
// The bytes depend on the instruction set the build targets (-march=native: Eigen's packet width and the FMA
// order of oneDNN's fp32 kernels), so the base was built and run on each kind of machine the project has run on;
// elsewhere the test skips and says how to record the hashes.
#include "surf/loop/experiment.h"

#include <gtest/gtest.h>

#include <cinttypes>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <unistd.h>

#include "surf/common/fnv1a.h"

namespace surf {
namespace {

namespace fs = std::filesystem;

uint64_t file_hash(const fs::path& path, uint64_t h) {
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_TRUE(in.good() || in.eof()) << path;
  return fnv1a(bytes.data(), bytes.size(), h);
}

// FNV-1a over the evaluation returns and the checkpoint files that hold the run's state: networks, optimisers,
// RNG states, replay buffer, reward model, pair and episode stores (experiment.ckpt holds wall time: left out).
uint64_t run_hash(const std::string& method) {
  const ExperimentConfig config =
      load_experiment_config(SURF_CONFIG_DEFAULT, "smoke", {"method=" + method, "precision=fp32"});
  Experiment experiment(config);
  struct Evaluations : ExperimentObserver {
    std::vector<double> returns;
    void on_evaluation(const EvaluationSummary& e) override {
      returns.insert(returns.end(), e.returns.begin(), e.returns.end());
    }
  } evaluations;
  experiment.run(&evaluations);
  const fs::path folder = fs::temp_directory_path() / ("surf_options_off_" + method + "_" + std::to_string(::getpid()));
  fs::remove_all(folder);
  experiment.save_checkpoint(folder.string());
  uint64_t h = fnv1a(evaluations.returns.data(), evaluations.returns.size() * sizeof(double));
  for (const char* name : {"agent.ckpt", "replay.ckpt", "reward.ckpt", "labelled_pairs.ckpt",
                           "unlabelled_pairs.ckpt", "episodes.ckpt", "learner.ckpt"}) {
    if (fs::exists(folder / name)) h = file_hash(folder / name, h);
  }
  fs::remove_all(folder);
  std::printf("options-off %s smoke run hash: 0x%016" PRIx64 "\n", method.c_str(), h);
  return h;
}

struct BaseHashes {
  const char* machine;
  uint64_t pebble, surf;
};

// Base f60aa00, printed by this test there.
#if defined(__AVX512F__)
constexpr BaseHashes kBase{"AVX-512 (AMD EPYC, avx512_bf16; recorded 2026-12-18)", 0xab298ef8612a0f00ull,
                           0x73204fdfe4dfb2b7ull};
#elif defined(__AVX2__) && defined(__FMA__)
constexpr BaseHashes kBase{"AVX2 + FMA (AMD EPYC; recorded 2026-12-17)", 0xd88efd41268056a5ull,
                           0xf1fe58c692ec371eull};
#else
constexpr BaseHashes kBase{nullptr, 0, 0};
#endif

void expect_base_hash(const std::string& method, uint64_t expected) {
  if (kBase.machine == nullptr)
    GTEST_SKIP() << "no base hashes recorded for this instruction set: build f60aa00 with this test as the "
                    "comment at the top says, and add its hashes";
  EXPECT_EQ(run_hash(method), expected) << "base hashes of " << kBase.machine;
}

TEST(OptionsOff, PebbleSmokeRunIsByteIdenticalToTheBaseCommit) { expect_base_hash("pebble", kBase.pebble); }

TEST(OptionsOff, SurfSmokeRunIsByteIdenticalToTheBaseCommit) { expect_base_hash("surf", kBase.surf); }

}  // namespace
}  // namespace surf
