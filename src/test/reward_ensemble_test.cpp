// The reward ensemble and its PEBBLE / SURF updates: predictions, save/load, determinism, and small learning
// tests on oracle labels of a synthetic reward.
// GCC 12 reports a false -Wmaybe-uninitialized inside Eigen's AVX-512 reductions used by the checks below.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include "surf/reward/reward_ensemble.h"

#include <chrono>
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "surf/reward/episode_store.h"
#include "surf/reward/reward_update.h"
#include "surf/teacher/scripted_teacher.h"

namespace surf::reward {
namespace {

constexpr int kObs = 4, kAct = 2;

// Smooth random trajectories with a known reward r = tanh(0.8 s0 - 0.6 s1 + 0.4 a0).
EpisodeStore synthetic_episodes(int episodes, int steps, uint64_t seed) {
  EpisodeStore store(kObs, kAct);
  Rng rng(seed);
  for (int e = 0; e < episodes; ++e) {
    Eigen::VectorXf s = Eigen::VectorXf::Zero(kObs);
    for (int t = 0; t < steps; ++t) {
      for (int i = 0; i < kObs; ++i) s(i) = 0.9f * s(i) + 0.4f * float(rng.normal());
      Eigen::VectorXf a(kAct);
      for (int i = 0; i < kAct; ++i) a(i) = float(rng.uniform(-1, 1));
      const float r = std::tanh(0.8f * s(0) - 0.6f * s(1) + 0.4f * a(0));
      store.add(s, a, r, t == steps - 1);
    }
  }
  return store;
}

RewardEnsembleConfig small_config(std::vector<int> hidden = {256, 256, 256}) {
  RewardEnsembleConfig c;
  c.obs_dim = kObs;
  c.action_dim = kAct;
  c.hidden = std::move(hidden);
  c.precision = nn::Precision::kFp32;
  return c;
}

// Fraction of held-out pairs (over their labelled window) whose true preference the ensemble mean agrees with.
double held_out_accuracy(RewardEnsemble& ensemble, const SegmentPairs& pairs, int start, int length) {
  MemberReturns r0, r1;
  SegmentPairs window(pairs.size(), length, pairs.feature_dim);
  for (int i = 0; i < pairs.size(); ++i) {
    window.first.middleRows(int64_t(i) * length, length) = pairs.first.middleRows(int64_t(i) * pairs.length + start, length);
    window.second.middleRows(int64_t(i) * length, length) =
        pairs.second.middleRows(int64_t(i) * pairs.length + start, length);
  }
  ensemble.segment_returns(window, r0, r1);
  int agree = 0;
  for (int i = 0; i < pairs.size(); ++i) {
    const double t0 = pairs.reward_first.row(i).segment(start, length).sum();
    const double t1 = pairs.reward_second.row(i).segment(start, length).sum();
    const double p0 = r0.col(i).mean(), p1 = r1.col(i).mean();
    agree += (t1 > t0) == (p1 > p0);
  }
  return agree / double(pairs.size());
}

// The oracle judging whole segments of `steps` steps.
teacher::TeacherConfig judge_whole(int steps) {
  teacher::TeacherConfig c = teacher::teacher_preset("oracle");
  c.segment = {steps, 0};
  return c;
}

TEST(RewardEnsemble, PredictIsTheMemberMeanInTanhRange) {
  Rng rng(1);
  RewardEnsembleConfig config = small_config({16, 16});
  config.predict_chunk = 7;  // exercise chunking and padding
  RewardEnsemble ensemble(config, rng);
  EXPECT_EQ(ensemble.size(), 3);
  Matrix x = Matrix::Random(20, kObs + kAct) * 3.0f;
  const Eigen::VectorXf mean = ensemble.predict(x);
  Eigen::VectorXf by_hand = Eigen::VectorXf::Zero(20);
  for (int m = 0; m < 3; ++m) {
    const Eigen::VectorXf r = ensemble.member_rewards(m, x);
    EXPECT_TRUE((r.array().abs() < 1.0f).all());
    by_hand += r / 3.0f;
    const Matrix direct = ensemble.member(m).predict(x);
    EXPECT_NEAR((direct.col(0) - r).cwiseAbs().maxCoeff(), 0.0f, 1e-6f);
  }
  EXPECT_NEAR((mean - by_hand).cwiseAbs().maxCoeff(), 0.0f, 1e-6f);
  // Split obs / action arrays give the same rewards.
  Matrix obs = x.leftCols(kObs), act = x.rightCols(kAct);
  Eigen::VectorXf split(20);
  ensemble.predict(obs.data(), act.data(), 20, split.data());
  EXPECT_NEAR((split - mean).cwiseAbs().maxCoeff(), 0.0f, 1e-6f);
  // Segment returns sum the member outputs over whole segments.
  SegmentPairs pairs(2, 10, kObs + kAct);
  pairs.first = x;
  pairs.second = -x;
  MemberReturns r0, r1;
  ensemble.segment_returns(pairs, r0, r1);
  EXPECT_NEAR(r0(1, 1), ensemble.member_rewards(1, x).segment(10, 10).sum(), 1e-5);
  EXPECT_THROW(ensemble.predict(Matrix::Zero(3, 5)), std::invalid_argument);
  Matrix bad = x;
  bad(0, 0) = NAN;
  EXPECT_THROW(ensemble.predict(bad), std::invalid_argument);
}

TEST(RewardEnsemble, PebbleLearnsOracleLabelsAndStopsEarly) {
  EpisodeStore episodes = synthetic_episodes(30, 120, 5);
  Rng rng(7);
  teacher::ScriptedTeacher oracle(teacher::teacher_preset("oracle"));
  PairStore labelled(50, kObs + kAct, 100000, true);
  const SegmentPairs train = episodes.sample_pairs(300, 50, rng);
  labelled.add_labelled(train, oracle.label(train.reward_first, train.reward_second, rng));
  const SegmentPairs test = episodes.sample_pairs(400, 50, rng);
  RewardEnsemble ensemble(small_config(), rng);
  const double before = held_out_accuracy(ensemble, test, 0, 50);
  PebbleUpdateConfig config;
  config.max_epochs = 40;
  const auto t0 = std::chrono::steady_clock::now();
  const RewardUpdateStats stats = pebble_update(ensemble, labelled, config, rng);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double after = held_out_accuracy(ensemble, test, 0, 50);
  std::printf("pebble: %d epochs, %lld steps, train acc %.3f, held-out %.3f -> %.3f, %.1f s\n", stats.epochs,
              (long long)stats.steps, stats.accuracy, before, after, seconds);
  EXPECT_GT(after, 0.9);
  EXPECT_EQ(stats.steps, int64_t(stats.epochs) * 3);  // ceil(300 / 128) = 3 steps per epoch
  if (stats.epochs < config.max_epochs) {
    EXPECT_GT(stats.accuracy, 0.97);  // stopped early only above 0.97
  }
}

TEST(RewardEnsemble, SurfLearnsWithPseudoLabelsAndCrops) {
  EpisodeStore episodes = synthetic_episodes(30, 120, 9);
  Rng rng(11);
  teacher::TeacherConfig tc = teacher::teacher_preset("oracle");
  tc.segment = {50, 5};
  teacher::ScriptedTeacher oracle(tc);
  PairStore labelled(60, kObs + kAct, 100000, true), unlabelled(60, kObs + kAct, 100000, false);
  const SegmentPairs train = episodes.sample_pairs(60, 60, rng);
  labelled.add_labelled(train, oracle.label(train.reward_first, train.reward_second, rng));
  unlabelled.add(episodes.sample_pairs(600, 60, rng));
  const SegmentPairs test = episodes.sample_pairs(400, 60, rng);
  RewardEnsemble ensemble(small_config({128, 128}), rng);
  SurfUpdateConfig config;
  config.mu = 1;
  config.tau = 0.95;
  config.iterations = 120;
  const auto t0 = std::chrono::steady_clock::now();
  const RewardUpdateStats stats = surf_update(ensemble, labelled, &unlabelled, config, rng);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double after = held_out_accuracy(ensemble, test, 5, 50);
  std::printf("surf: %lld steps, train acc %.3f, confident %.3f, loss_u %.4f, held-out %.3f, %.1f s\n",
              (long long)stats.steps, stats.accuracy, stats.confident_fraction, stats.unlabelled_loss, after, seconds);
  EXPECT_EQ(stats.steps, 120);
  EXPECT_GT(after, 0.85);
  EXPECT_GT(stats.confident_fraction, 0.0);
  EXPECT_GT(stats.unlabelled_loss, 0.0);
  EXPECT_EQ(surf_iterations(1000, 10, 128), 79);
  EXPECT_EQ(surf_iterations(1000, 100, 128), 782);
  EXPECT_EQ(surf_iterations(20, 50, 128), 8);
  // SSL on without unlabelled data is an error; off is fine.
  EXPECT_THROW(surf_update(ensemble, labelled, nullptr, config, rng), std::invalid_argument);
  config.ssl = false;
  config.iterations = 2;
  EXPECT_EQ(surf_update(ensemble, labelled, nullptr, config, rng).confident_fraction, 0.0);
}

TEST(RewardEnsemble, SameSeedSameModelAndSaveLoadResumesExactly) {
  EpisodeStore episodes = synthetic_episodes(6, 80, 3);
  auto train_once = [&](uint64_t seed, RewardEnsemble** keep) {
    Rng rng(seed);
    auto* ensemble = new RewardEnsemble(small_config({32, 32}), rng);
    PairStore labelled(60, kObs + kAct, 1000, true), unlabelled(60, kObs + kAct, 1000, false);
    teacher::ScriptedTeacher oracle(judge_whole(60));  // whole 60-step segments
    SegmentPairs pairs = episodes.sample_pairs(40, 60, rng);
    labelled.add_labelled(pairs, oracle.label(pairs.reward_first, pairs.reward_second, rng));
    unlabelled.add(episodes.sample_pairs(100, 60, rng));
    SurfUpdateConfig config;
    config.iterations = 5;
    config.mu = 1;
    config.augmentation.kind = StateAugmentation::kRandomAmplitudeScaling;
    surf_update(*ensemble, labelled, &unlabelled, config, rng);
    PebbleUpdateConfig pebble;
    pebble.max_epochs = 2;
    pebble_update(*ensemble, labelled, pebble, rng);
    *keep = ensemble;
    return labelled.size();
  };
  RewardEnsemble *a = nullptr, *b = nullptr, *c = nullptr;
  train_once(42, &a);
  train_once(42, &b);
  train_once(43, &c);
  Matrix x = Matrix::Random(50, kObs + kAct);
  EXPECT_EQ(a->predict(x), b->predict(x));
  EXPECT_NE(a->predict(x), c->predict(x));

  // Save, load into a differently initialised ensemble, and continue both identically (Adam state included).
  const std::string path = ::testing::TempDir() + "/reward_ensemble.ckpt";
  a->save(path);
  Rng other(999);
  RewardEnsemble loaded(small_config({32, 32}), other);
  loaded.load(path);
  EXPECT_EQ(loaded.predict(x), a->predict(x));
  EXPECT_EQ(loaded.optimizer().steps(), a->optimizer().steps());
  PairStore labelled(50, kObs + kAct, 100, true);
  Rng data(5);
  SegmentPairs pairs = episodes.sample_pairs(20, 50, data);
  std::vector<int> labels(20);
  for (int i = 0; i < 20; ++i) labels[i] = i % 2;
  labelled.add(pairs, labels);
  PebbleUpdateConfig pebble;
  pebble.max_epochs = 3;
  pebble.stop_accuracy = 2.0;  // never stop early
  Rng r1(8), r2(8);
  pebble_update(*a, labelled, pebble, r1);
  pebble_update(loaded, labelled, pebble, r2);
  EXPECT_EQ(loaded.predict(x), a->predict(x));
  // Mismatched configuration is a clear error.
  Rng r3(1);
  RewardEnsemble wrong(small_config({32, 16}), r3);
  EXPECT_ANY_THROW(wrong.load(path));
  RewardEnsembleConfig two = small_config({32, 32});
  two.members = 2;
  RewardEnsemble fewer(two, r3);
  EXPECT_THROW(fewer.load(path), std::invalid_argument);
  EXPECT_THROW(loaded.load(path + ".missing"), std::runtime_error);
  std::remove(path.c_str());
  delete a;
  delete b;
  delete c;
}

// 30 oracle-labelled and 200 unlabelled pairs of whole 60-step segments of a synthetic reward: the stores of
// the tests that compare two update paths.
struct SmallSurfData {
  PairStore labelled{60, kObs + kAct, 1000, true}, unlabelled{60, kObs + kAct, 1000, false};
  SmallSurfData() {
    EpisodeStore episodes = synthetic_episodes(8, 100, 21);
    Rng data(4);
    teacher::ScriptedTeacher oracle(judge_whole(60));
    SegmentPairs pairs = episodes.sample_pairs(30, 60, data);
    labelled.add_labelled(pairs, oracle.label(pairs.reward_first, pairs.reward_second, data));
    unlabelled.add(episodes.sample_pairs(200, 60, data));
  }
  // 30 SURF iterations (mu 1, tau 0.9: some pairs confident, some not, so both unlabelled paths run) of a
  // fresh seed-77 ensemble; its predictions on x.
  RewardUpdateStats train(nn::Precision precision, bool skip_unconfident, bool skip_zero_rows,
                          const Matrix& x, std::vector<Eigen::VectorXf>& predictions) {
    Rng rng(77);
    RewardEnsembleConfig ensemble_config = small_config({64, 64});
    ensemble_config.precision = precision;
    RewardEnsemble ensemble(ensemble_config, rng);
    SurfUpdateConfig config;
    config.mu = 1;
    config.tau = 0.9;
    config.iterations = 30;
    config.skip_unconfident_pairs = skip_unconfident;
    config.skip_zero_gradient_rows = skip_zero_rows;
    const RewardUpdateStats stats = surf_update(ensemble, labelled, &unlabelled, config, rng);
    predictions.push_back(ensemble.predict(x));
    return stats;
  }
};

TEST(RewardEnsemble, SkippingUnconfidentPairsGivesTheSameModel) {
  SmallSurfData d;
  const Matrix x = Matrix::Random(64, kObs + kAct);
  std::vector<Eigen::VectorXf> predictions;
  std::vector<RewardUpdateStats> all_stats;
  for (bool skip : {true, false})
    all_stats.push_back(d.train(nn::Precision::kFp32, skip, false, x, predictions));
  EXPECT_GT(all_stats[0].confident_fraction, 0.05);
  EXPECT_LT(all_stats[0].confident_fraction, 0.95);
  EXPECT_NEAR(all_stats[0].confident_fraction, all_stats[1].confident_fraction, 1e-3);
  EXPECT_NEAR(all_stats[0].unlabelled_loss, all_stats[1].unlabelled_loss, 1e-4);
  EXPECT_LT((predictions[0] - predictions[1]).cwiseAbs().maxCoeff(), 1e-3f);
}

TEST(RewardEnsemble, SkippingZeroGradientRowsGivesTheSameModel) {
  // reward.skip_zero_gradient_rows: the backward passes over the rows with a nonzero gradient only (crops,
  // confident pairs) train the same model as the full passes, up to the order of the gradient sums (here fp32
  // differs in the last bits, bf16 not at all); on both unlabelled paths (compact and full), in both
  // precisions.
  SmallSurfData d;
  const Matrix x = Matrix::Random(64, kObs + kAct);
  for (nn::Precision precision : {nn::Precision::kFp32, nn::Precision::kBf16}) {
    if (precision == nn::Precision::kBf16 && !nn::cpu_supports_bf16()) continue;
    for (bool skip_unconfident : {true, false}) {
      SCOPED_TRACE(std::string(nn::to_string(precision)) + (skip_unconfident ? " compact" : " full"));
      std::vector<Eigen::VectorXf> predictions;
      std::vector<RewardUpdateStats> all_stats;
      for (bool skip_rows : {false, true})
        all_stats.push_back(d.train(precision, skip_unconfident, skip_rows, x, predictions));
      EXPECT_GT(all_stats[0].confident_fraction, 0.05);
      EXPECT_LT(all_stats[0].confident_fraction, 0.95);
      EXPECT_NEAR(all_stats[0].confident_fraction, all_stats[1].confident_fraction, 1e-2);
      EXPECT_NEAR(all_stats[0].labelled_loss, all_stats[1].labelled_loss, 1e-3);
      const float scale = predictions[0].cwiseAbs().maxCoeff();
      EXPECT_GT(scale, 0.0f);
      EXPECT_LT((predictions[0] - predictions[1]).cwiseAbs().maxCoeff() / scale,
                precision == nn::Precision::kFp32 ? 1e-3f : 2e-2f);
    }
  }
}

TEST(RewardEnsemble, Bf16PrecisionTrainsToo) {
  if (!nn::cpu_supports_bf16()) GTEST_SKIP() << "no bf16 on this CPU";
  EpisodeStore episodes = synthetic_episodes(20, 120, 15);
  Rng rng(17);
  teacher::ScriptedTeacher oracle(teacher::teacher_preset("oracle"));
  PairStore labelled(50, kObs + kAct, 10000, true);
  const SegmentPairs train = episodes.sample_pairs(256, 50, rng);
  labelled.add_labelled(train, oracle.label(train.reward_first, train.reward_second, rng));
  RewardEnsembleConfig config = small_config();
  config.precision = nn::Precision::kBf16;
  RewardEnsemble ensemble(config, rng);
  EXPECT_EQ(ensemble.precision(), nn::Precision::kBf16);
  PebbleUpdateConfig pebble;
  pebble.max_epochs = 30;
  pebble_update(ensemble, labelled, pebble, rng);
  EXPECT_GT(held_out_accuracy(ensemble, episodes.sample_pairs(400, 50, rng), 0, 50), 0.88);
}

}  // namespace
}  // namespace surf::reward
