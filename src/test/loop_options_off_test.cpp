// With every beyond-SURF option off (QPA pool/augmentation/schedule/hybrid replay, RUNE), a seeded fp32 smoke
// run of pebble and of surf is byte-identical to the code before those options existed (base commit f60aa00).
//
// How the expected hashes were obtained: `git archive f60aa00 src launch` into a separate folder, this test file
// copied into its src/test/, built there (Release, the same flags) and run; the hashes it printed are the
// constants below. A change of them means the default run changed: it must not, unless on purpose (then
// rebuild the base and re-record, saying why in the commit).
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

TEST(OptionsOff, PebbleSmokeRunIsByteIdenticalToTheBaseCommit) {
  EXPECT_EQ(run_hash("pebble"), 0xd88efd41268056a5ull);  // base f60aa00, printed by this test there
}

TEST(OptionsOff, SurfSmokeRunIsByteIdenticalToTheBaseCommit) {
  EXPECT_EQ(run_hash("surf"), 0xf1fe58c692ec371eull);  // base f60aa00, printed by this test there
}

}  // namespace
}  // namespace surf
