// Seeded byte flips and truncations of every checkpoint kind the core writes (episode store, pair store,
// reward ensemble, replay buffer, and a whole experiment checkpoint folder): each damaged file is a clear error
// naming the file, never a crash and never a load that "succeeds" with other data; the object a failed load
// was called on keeps its previous contents.
#include <algorithm>
#include <filesystem>
#include <functional>
#include <string>

#include <gtest/gtest.h>

#include "surf/loop/experiment.h"
#include "surf/reward/episode_store.h"
#include "surf/reward/pair_store.h"
#include "surf/reward/reward_ensemble.h"
#include "surf/rl/replay_buffer.h"
#include "test/corruption_mutations.h"

namespace surf {
namespace {
namespace fs = std::filesystem;
using test::apply_mutation;
using test::Mutation;
using test::random_mutation;
using test::read_file_bytes;
using test::write_file_bytes;

constexpr int kMutationsPerKind = 200;

std::string temp_path(const std::string& name) { return (fs::temp_directory_path() / ("surf_corrupt_" + name)).string(); }

void fill_episodes(reward::EpisodeStore& store, int episodes, int steps, float offset) {
  for (int e = 0; e < episodes; ++e)
    for (int t = 0; t < steps; ++t)
      store.add(Eigen::Vector3f(offset + e, float(t), 0.5f), Eigen::Vector2f(0.1f * t, -0.2f), offset + t,
                t == steps - 1);
}

// Runs `load(path)` on every seeded mutation of the intact file at `path`: each must throw a std::exception
// whose message names the file, and `fingerprint()` (the target's contents) must not change.
void expect_every_mutation_refused(const std::string& path, uint64_t seed, const std::function<void(const std::string&)>& load,
                                   const std::function<std::string()>& fingerprint) {
  const std::string intact = read_file_bytes(path);
  ASSERT_GT(intact.size(), 64u);
  const std::string damaged_path = path + ".damaged";
  const std::string before = fingerprint();
  Rng rng(seed);
  int flips = 0, truncations = 0;
  for (int k = 0; k < kMutationsPerKind; ++k) {
    const Mutation m = random_mutation(intact.size(), rng);
    write_file_bytes(damaged_path, apply_mutation(intact, m));
    std::string error;
    try {
      load(damaged_path);
    } catch (const std::exception& e) {
      error = e.what();
    }
    ASSERT_FALSE(error.empty()) << path << ": " << m.describe() << " loaded without an error";
    EXPECT_NE(error.find(damaged_path), std::string::npos) << m.describe() << ": " << error;
    ASSERT_EQ(fingerprint(), before) << path << ": " << m.describe() << " changed the target (" << error << ")";
    (m.truncate ? truncations : flips) += 1;
  }
  EXPECT_GT(flips, kMutationsPerKind / 3);
  EXPECT_GT(truncations, kMutationsPerKind / 5);
  fs::remove(damaged_path);
}

TEST(CorruptCheckpoints, EpisodeStore) {
  reward::EpisodeStore written(3, 2);
  fill_episodes(written, 3, 40, 0.0f);
  const std::string path = temp_path("episodes.ckpt");
  written.save(path);
  reward::EpisodeStore target(3, 2);
  fill_episodes(target, 2, 25, 100.0f);
  expect_every_mutation_refused(
      path, 1, [&](const std::string& p) { target.load(p); },
      [&] { return std::to_string(target.content_hash()) + "/" + std::to_string(target.in_progress_steps()); });
  target.load(path);  // the intact file still loads
  EXPECT_EQ(target.content_hash(), written.content_hash());
  fs::remove(path);
}

TEST(CorruptCheckpoints, PairStore) {
  reward::EpisodeStore episodes(3, 2);
  fill_episodes(episodes, 3, 40, 0.0f);
  Rng rng(2);
  reward::PairStore written(10, 5, 100, true), target(10, 5, 100, true);
  written.add(episodes.sample_pairs(12, 10, rng), std::vector<int>(12, 1));
  target.add(episodes.sample_pairs(3, 10, rng), {0, 1, -1});
  const std::string path = temp_path("pairs.ckpt"), snapshot = temp_path("pairs_snapshot.ckpt");
  written.save(path);
  expect_every_mutation_refused(
      path, 2, [&](const std::string& p) { target.load(p); },
      [&] {
        target.save(snapshot);
        return read_file_bytes(snapshot);
      });
  fs::remove(path);
  fs::remove(snapshot);
}

TEST(CorruptCheckpoints, RewardEnsemble) {
  reward::RewardEnsembleConfig config;
  config.obs_dim = 3;
  config.action_dim = 2;
  config.hidden = {8, 8};
  config.precision = nn::Precision::kFp32;
  Rng a(3), b(4);
  reward::RewardEnsemble written(config, a), target(config, b);
  const std::string path = temp_path("reward.ckpt");
  written.save(path);
  reward::Matrix probe = reward::Matrix::Random(6, 5);
  expect_every_mutation_refused(
      path, 3, [&](const std::string& p) { target.load(p); },
      [&] {
        const Eigen::VectorXf r = target.predict(probe);
        return std::string(reinterpret_cast<const char*>(r.data()), r.size() * sizeof(float));
      });
  fs::remove(path);
}

TEST(CorruptCheckpoints, ReplayBuffer) {
  rl::ReplayBuffer written(3, 2, 100), target(3, 2, 100);
  for (int i = 0; i < 30; ++i)
    written.add(Eigen::Vector3f(i, 1, 2), Eigen::Vector2f(0.1f, 0.2f), float(i), Eigen::Vector3f(i + 1, 1, 2),
                i % 10 == 9, false);
  target.add(Eigen::Vector3f(7, 7, 7), Eigen::Vector2f(0, 0), 7.0f, Eigen::Vector3f(7, 7, 7), false, false);
  const std::string path = temp_path("replay.ckpt");
  written.save(path);
  expect_every_mutation_refused(
      path, 4, [&](const std::string& p) { target.load(p); },
      [&] {
        const auto r = target.rewards();
        return std::to_string(target.size()) + ":" +
               std::string(reinterpret_cast<const char*>(r.data()), r.size() * sizeof(float));
      });
  fs::remove(path);
}

TEST(CorruptCheckpoints, ExperimentFolderNamesTheDamagedFile) {
  const ExperimentConfig config = load_experiment_config(
      SURF_CONFIG_DEFAULT, "smoke",
      {"method=pebble", "precision=fp32", "steps=300", "schedule.checkpoint_every=0", "schedule.seed_steps=100"});
  const std::string folder = temp_path("experiment");
  fs::remove_all(folder);
  {
    Experiment run(config);
    run.run();
    run.save_checkpoint(folder);
  }
  std::vector<std::string> files;
  for (const auto& entry : fs::directory_iterator(folder)) files.push_back(entry.path().filename().string());
  std::sort(files.begin(), files.end());
  ASSERT_GE(files.size(), 4u);
  Rng rng(5);
  for (int k = 0; k < 40; ++k) {
    const std::string name = files[static_cast<size_t>(rng.integer(0, int64_t(files.size()) - 1))];
    const std::string path = folder + "/" + name, intact = read_file_bytes(path);
    const Mutation m = random_mutation(intact.size(), rng);
    write_file_bytes(path, apply_mutation(intact, m));
    std::string error;
    try {
      Experiment resumed(config);
      resumed.load_checkpoint(folder);
    } catch (const std::exception& e) {
      error = e.what();
    }
    write_file_bytes(path, intact);
    ASSERT_FALSE(error.empty()) << name << ": " << m.describe() << " loaded without an error";
    EXPECT_NE(error.find(name), std::string::npos) << name << ": " << m.describe() << ": " << error;
  }
  Experiment resumed(config);  // the repaired folder loads again
  EXPECT_NO_THROW(resumed.load_checkpoint(folder));
  fs::remove_all(folder);
}

}  // namespace
}  // namespace surf
