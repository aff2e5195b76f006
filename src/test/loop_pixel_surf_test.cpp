// SURF from pixels (docs/pixels.md, spec/pixels.md §4-7): its settings from the observation section, sessions on
// pixel PEBBLE's schedule with the unlabelled pool growing by queries x unlabelled_ratio and 20 x ceil(N / 16)
// iterations per session (here smaller), one Adam step per member in turn, the same reward.ckpt bytes for the
// same seed, and a resume between sessions that ends byte-identical to the uninterrupted run.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "run_test_util.h"
#include "surf/loop/experiment.h"
#include "pixel_reward_test_util.h"
#include "surf/loop/pixel_surf.h"
#include "surf/loop/run_recorder.h"
#include "surf/nn/precision.h"
#include "surf/rl/drqv2.h"

namespace surf {
namespace {
using test::quiet;
using test::read_bytes;
using test::expect_same_run;
using test::rows_without_times;
using test::run_whole_and_resumed;
namespace fs = std::filesystem;

std::string fresh_folder(const std::string& name) { return test::fresh_folder("surf_pixel_surf_test_", name); }

std::vector<std::string> fields(const std::string& row) {
  std::vector<std::string> out;
  std::stringstream in(row);
  for (std::string f; std::getline(in, f, ',');) out.push_back(f);
  return out;
}

// 32x32 frames, tiny networks; sessions at steps 500 and 600 (10 queries each), segments of 20 + 2 x 2 steps.
ExperimentConfig tiny_surf_config(int64_t steps, int64_t checkpoint_every, std::vector<std::string> extra = {}) {
  std::vector<std::string> specific = {"reward.ensemble=2", "reward.batch=8", "reward.surf_update=2",
                                       "surf.unlabelled_ratio=2", "surf.threshold=0.6"};
  specific.insert(specific.end(), extra.begin(), extra.end());
  return load_experiment_config(SURF_CONFIG_DEFAULT, "smoke",
                                test::tiny_pixel_preference_overrides("surf", steps, checkpoint_every, specific));
}

TEST(PixelSurfTest, SettingsComeFromTheObservationSectionAndOthersAreRefused) {
  const ExperimentConfig walker =
      load_experiment_config(SURF_CONFIG_DEFAULT, "paper", {"method=surf", "observation=pixels"});
  EXPECT_EQ(walker.reward.lr, 3e-5);
  EXPECT_EQ(walker.reward.surf_update, 20);
  EXPECT_EQ(walker.reward.batch, 16);
  EXPECT_EQ(walker.surf.threshold, 0.99);
  EXPECT_EQ(walker.surf.mu, 1.0);
  EXPECT_EQ(walker.surf.lambda, 0.1);
  EXPECT_EQ(walker.surf.unlabelled_ratio, 5);
  EXPECT_EQ(walker.surf.window, 2);
  EXPECT_EQ(walker.surf.crop, 2);
  EXPECT_EQ(walker.feedback.budget, 200);
  EXPECT_EQ(walker.feedback.interval, 15000);
  EXPECT_EQ(walker.pixels.labelled_capacity, 2000);
  EXPECT_EQ(walker.pixels.unlabelled_capacity, 10000);
  EXPECT_EQ(walker.pixels.reward_precision, "fp32");  // S's; bf16 only when asked for
  const ExperimentConfig cheetah =
      load_experiment_config(SURF_CONFIG_DEFAULT, "paper", {"method=surf", "observation=pixels", "task=cheetah-run"});
  EXPECT_EQ(cheetah.surf.lambda, 1.0);
  EXPECT_EQ(cheetah.surf.window, 5);
  EXPECT_EQ(cheetah.surf.crop, 5);
  EXPECT_EQ(cheetah.surf.threshold, 0.99);  // not the state cheetah's 0.999
  const ExperimentConfig quadruped = load_experiment_config(
      SURF_CONFIG_DEFAULT, "paper", {"method=surf", "observation=pixels", "task=quadruped-walk"});
  EXPECT_EQ(quadruped.surf.unlabelled_ratio, 5);  // not the state quadruped's 10
  EXPECT_EQ(quadruped.feedback.per_round, 50);
  // pebble keeps its own values.
  const ExperimentConfig pebble =
      load_experiment_config(SURF_CONFIG_DEFAULT, "paper", {"method=pebble", "observation=pixels"});
  EXPECT_EQ(pebble.reward.lr, 1e-4);
  EXPECT_THROW(load_experiment_config(SURF_CONFIG_DEFAULT, "paper",
                                      {"method=surf", "observation=pixels", "surf.augmentation=ras"}),
               std::invalid_argument);
  EXPECT_THROW(load_experiment_config(SURF_CONFIG_DEFAULT, "paper",
                                      {"method=surf", "observation=pixels", "surf.crop=5"}),  // > 2w
               std::invalid_argument);
  EXPECT_THROW(load_experiment_config(SURF_CONFIG_DEFAULT, "paper",
                                      {"method=surf", "observation=pixels", "feedback.sampler=disagreement"}),
               std::invalid_argument);
  EXPECT_THROW(load_experiment_config(SURF_CONFIG_DEFAULT, "paper",
                                      {"method=surf", "observation=pixels", "pixels.reward_precision=auto"}),
               std::invalid_argument);
}

TEST(PixelSurfTest, SessionsOnScheduleWithThePoolTheIterationsAndTheCapacities) {
  const std::string folder = fresh_folder("smoke");
  {
    // Batches of 4; at most 16 labelled and 30 unlabelled pairs kept (the oldest dropped).
    Experiment experiment(tiny_surf_config(
        700, 0, {"reward.batch=4", "pixels.labelled_capacity=16", "pixels.unlabelled_capacity=30"}));
    RunRecorder recorder(experiment, quiet(folder));
    experiment.run(&recorder);
    EXPECT_EQ(experiment.total_feedback(), 20);
    EXPECT_EQ(experiment.pixel_agent().updates(), 100 + 99);  // the critic reset's 100, then every even step
  }
  const auto feedback = rows_without_times(folder + "/feedback.csv");
  ASSERT_EQ(feedback.size(), 3u);
  const auto first = fields(feedback[1]), second = fields(feedback[2]);
  // round, step, asked, labelled, total, labelled total, unlabelled pairs, agreement, reward steps, epochs
  EXPECT_EQ(first[0] + "," + first[1] + "," + first[4] + "," + first[6], "0,500,10,20");
  EXPECT_EQ(second[0] + "," + second[1] + "," + second[4] + "," + second[6], "1,600,20,30");  // 40 capped at 30
  // reward_steps = members x surf_update x ceil(kept labelled / batch): 2 x 2 x 3, then 2 x 2 x 4 (16 of the 20
  // labels kept; all 20 would be 2 x 2 x 5).
  EXPECT_EQ(first[8], "12");
  EXPECT_EQ(second[8], "16");
  EXPECT_EQ(first[9], "2");
  const double confident = std::stod(second[13]);
  EXPECT_GE(confident, 0.0);
  EXPECT_LE(confident, 1.0);
  const auto train = rows_without_times(folder + "/train.csv");
  ASSERT_EQ(train.size(), 2u);
  const auto row = fields(train[1]);
  EXPECT_NE(row[2], row[3]) << "the stored reward is the model's, not the true one: " << train[1];
  fs::remove_all(folder);
}

// The reward.ckpt bytes of a run of the first session only.
std::string reward_checkpoint(const ExperimentConfig& config, const std::string& name) {
  const std::string folder = fresh_folder(name);
  {
    Experiment experiment(config);
    RunRecorder recorder(experiment, quiet(folder));
    experiment.run(&recorder);
    recorder.checkpoint();
  }
  const std::string bytes = read_bytes(folder + "/checkpoint/reward.ckpt");
  fs::remove_all(folder);
  return bytes;
}

TEST(PixelSurfTest, SameSeedGivesTheSameRewardCheckpoint) {
  const ExperimentConfig config = tiny_surf_config(520, 0);  // the first session only
  const std::string a = reward_checkpoint(config, "same0"), b = reward_checkpoint(config, "same1");
  EXPECT_FALSE(a.empty());
  EXPECT_TRUE(a == b);
}

// pixels.reward_precision = bf16 reaches the model: the same seed gives the same reward.ckpt again, and another
// one than fp32's.
TEST(PixelSurfTest, Bf16RewardModelIsTakenAndReproducible) {
  if (!nn::cpu_supports_bf16()) GTEST_SKIP() << "no AVX512-BF16 on this CPU";
  const ExperimentConfig bf16 = tiny_surf_config(520, 0, {"pixels.reward_precision=bf16"});
  const std::string a = reward_checkpoint(bf16, "bf16_0"), b = reward_checkpoint(bf16, "bf16_1");
  const std::string fp32 = reward_checkpoint(tiny_surf_config(520, 0, {"pixels.reward_precision=fp32"}), "fp32");
  EXPECT_FALSE(a.empty());
  EXPECT_TRUE(a == b);
  EXPECT_FALSE(a == fp32);
}

TEST(PixelSurfTest, ResumedRunIsByteIdenticalToTheUninterruptedOne) {
  const ExperimentConfig config = tiny_surf_config(700, 300);  // checkpoints at 300 and 600 (before round 2)
  const std::string whole = fresh_folder("whole"), resumed = fresh_folder("resumed");
  run_whole_and_resumed(config, whole, resumed, 650, [](const Experiment& experiment) {
    ASSERT_EQ(experiment.step_count(), 600);
    EXPECT_EQ(experiment.total_feedback(), 10);
  });
  expect_same_run(whole, resumed, {"agent.ckpt", "replay.ckpt", "replay.ckpt.frames0", "pixel.ckpt", "reward.ckpt"});
  fs::remove_all(whole);
  fs::remove_all(resumed);
}

// A synthetic replay of grey frames: 3 complete episodes of 30 steps, reward = the brightness seen.
rl::FrameReplay grey_replay() {
  rl::FrameReplayConfig c;
  c.channels = 1;
  c.height = c.width = 20;
  c.action_dim = 2;
  c.frame_stack = 3;
  c.capacity = 1000;
  rl::FrameReplay replay(c);
  Rng rng(31);
  std::vector<uint8_t> frame(replay.frame_bytes());
  for (int e = 0; e < 3; ++e) {
    for (auto& v : frame) v = static_cast<uint8_t>(rng.integer(0, 255));
    replay.start_episode(frame.data());
    for (int t = 1; t <= 30; ++t) {
      const float reward = frame[0] / 255.0f;
      for (auto& v : frame) v = static_cast<uint8_t>(rng.integer(0, 255));
      const Eigen::Vector2f a(static_cast<float>(rng.uniform(-1, 1)), static_cast<float>(rng.uniform(-1, 1)));
      replay.add(frame.data(), a, 0.0f, reward);
    }
    replay.end_episode();
  }
  return replay;
}

reward::PixelRewardConfig grey_model() {
  reward::PixelRewardConfig c = reward::test::small_pixel_reward_config();
  c.lr = 1e-3f;
  return c;
}

std::vector<float> weights(reward::PixelRewardModel& model, int m) {
  std::vector<float> out;
  for (nn::Parameter* p : model.parameters(m))
    out.insert(out.end(), p->value().data(), p->value().data() + p->value().size());
  return out;
}

TEST(PixelSurfTest, EachMemberTakesItsOwnAdamStepInTurn) {
  const rl::FrameReplay replay = grey_replay();
  PixelQuerySpec query;
  query.label_steps = 6;
  query.shift = 2;
  Rng rng(37);
  std::vector<PixelPair> labelled = sample_pixel_pairs(replay, 1, query, rng);
  label_pixel_pairs(replay, query, labelled);
  const std::vector<PixelPair> unlabelled = sample_pixel_pairs(replay, 1, query, rng);
  PixelSurfSpec spec;
  spec.reward_update = 1;
  spec.batch = spec.unlabelled_batch = 1;
  spec.crop = 2;
  spec.tau = 0.5;  // the one unlabelled pair is confident: both terms are in every step
  spec.lambda = 1.0;
  spec.tda = false;  // centre windows: no draw, so the steps can be replayed by hand below
  reward::PixelRewardModel trained(grey_model(), 41), by_hand(grey_model(), 41), summed(grey_model(), 41);
  Rng train_rng(43);
  const PixelSurfStats stats = train_surf_pixel(trained, replay, query, labelled, unlabelled, spec, train_rng);
  EXPECT_EQ(stats.iterations, 1);
  EXPECT_EQ(trained.adam_steps(), 2);
  EXPECT_EQ(stats.unlabelled_seen, 2);
  // By hand, S's order: zero every gradient, member m's loss, one Adam step; member 1 stays put at member 0's
  // first step (no gradient, no momentum yet) and moves at its own.
  reward::PixelSurfBatch batch;
  gather_pixel_pairs(replay, query, labelled, batch.labelled);
  gather_pixel_pairs(replay, query, unlabelled, batch.unlabelled);
  reward::CropConfig crop;
  crop.segment_length = query.stored_steps();
  crop.base_length = query.label_steps;
  crop.crop_range = 2;
  batch.labelled_crops = batch.unlabelled_crops = reward::centre_masks(1, crop);
  reward::PixelSurfLossConfig loss;
  loss.label_steps = query.label_steps;
  loss.tau = 0.5;
  loss.lambda = 1.0;
  const std::vector<float> member1_before = weights(by_hand, 1), member0_before = weights(by_hand, 0);
  for (int m = 0; m < 2; ++m) {
    by_hand.zero_grad();
    reward::pixel_surf_member_loss(by_hand, m, batch, loss);
    by_hand.adam_step();
    if (m == 0) {
      EXPECT_NE(weights(by_hand, 0), member0_before);
      EXPECT_EQ(weights(by_hand, 1), member1_before) << "member 1 moved at member 0's step";
    } else {
      EXPECT_NE(weights(by_hand, 1), member1_before);
    }
  }
  for (int m = 0; m < 2; ++m) EXPECT_EQ(weights(trained, m), weights(by_hand, m)) << "member " << m;
  // State SURF's order (both members' losses, then one step) gives other weights.
  summed.zero_grad();
  for (int m = 0; m < 2; ++m) reward::pixel_surf_member_loss(summed, m, batch, loss);
  summed.adam_step();
  EXPECT_NE(weights(summed, 1), weights(trained, 1));
}

TEST(PixelSurfTest, IterationsAreRewardUpdateTimesTheLabelledBatches) {
  EXPECT_EQ(pixel_surf_iterations(20, 10, 16), 20);   // walker's first session: 10 labels
  EXPECT_EQ(pixel_surf_iterations(20, 200, 16), 260);  // its last: 20 x 13
  EXPECT_EQ(pixel_surf_iterations(20, 2000, 16), 2500);
}

}  // namespace
}  // namespace surf
