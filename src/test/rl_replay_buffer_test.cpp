// Replay buffer: storage, uniform sampling, wrap-around, chunked relabelling, checkpoint round trip and
// errors. GCC 12 reports a false -Wmaybe-uninitialized inside Eigen's AVX-512 kernels used below.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

#include "surf/rl/replay_buffer.h"

namespace surf::rl {
namespace {

Eigen::VectorXf vec(std::initializer_list<float> values) {
  Eigen::VectorXf v(values.size());
  int i = 0;
  for (float x : values) v(i++) = x;
  return v;
}

void fill(ReplayBuffer& buffer, int count) {
  for (int i = 0; i < count; ++i) {
    const float f = static_cast<float>(i);
    buffer.add(vec({f, -f}), vec({0.5f * f}), 10.0f + f, vec({f + 1, -f - 1}), i % 5 == 4, i % 7 == 6);
  }
}

TEST(ReplayBufferTest, StoresAndGathers) {
  ReplayBuffer buffer(2, 1, 100);
  fill(buffer, 10);
  EXPECT_EQ(buffer.size(), 10);
  Batch batch;
  buffer.gather({3, 6}, batch);
  EXPECT_EQ(batch.obs(0, 1), -3.0f);
  EXPECT_EQ(batch.action(1, 0), 3.0f);
  EXPECT_EQ(batch.reward(0, 0), 13.0f);
  EXPECT_EQ(batch.next_obs(1, 0), 7.0f);
  EXPECT_EQ(batch.not_done(0, 0), 1.0f);
  EXPECT_EQ(batch.not_done_no_max(1, 0), 0.0f);  // i = 6 -> done_no_max
  EXPECT_THROW(buffer.gather({10}, batch), std::invalid_argument);
  EXPECT_THROW(buffer.add(vec({1}), vec({1}), 0, vec({1, 2}), false, false), std::invalid_argument);
  EXPECT_THROW(buffer.add(vec({1, NAN}), vec({1}), 0, vec({1, 2}), false, false), std::invalid_argument);
}

TEST(ReplayBufferTest, SamplesUniformlyFromStoredRange) {
  ReplayBuffer buffer(2, 1, 1000);
  fill(buffer, 20);
  Rng rng(5);
  std::vector<int> counts(20, 0);
  Batch batch;
  for (int round = 0; round < 200; ++round) {
    buffer.sample(100, rng, batch);
    for (int i = 0; i < batch.size(); ++i) {
      const int index = static_cast<int>(batch.obs(i, 0));
      ASSERT_GE(index, 0);
      ASSERT_LT(index, 20);
      ++counts[index];
    }
  }
  for (int c : counts) EXPECT_NEAR(c, 1000, 150);  // 20000 draws over 20 rows
  ReplayBuffer empty(2, 1, 10);
  EXPECT_THROW(empty.sample(4, rng, batch), std::invalid_argument);
}

TEST(ReplayBufferTest, WrapsWhenFull) {
  ReplayBuffer buffer(2, 1, 8);
  fill(buffer, 11);
  EXPECT_TRUE(buffer.full());
  EXPECT_EQ(buffer.size(), 8);
  EXPECT_EQ(buffer.observations()(0, 0), 8.0f);  // slots 0..2 overwritten by transitions 8..10
  EXPECT_EQ(buffer.observations()(3, 0), 3.0f);
}

TEST(ReplayBufferTest, RelabelsEverythingInChunks) {
  ReplayBuffer buffer(2, 1, 100);
  fill(buffer, 45);
  std::vector<int64_t> chunk_sizes;
  buffer.relabel(
      [&](const Matrix& obs, const Matrix& action, Matrix& reward) {
        chunk_sizes.push_back(obs.rows());
        reward = obs.col(0) + 2.0f * action.col(0);
      },
      20);
  EXPECT_EQ(chunk_sizes, (std::vector<int64_t>{20, 20, 5}));
  for (int i = 0; i < 45; ++i) EXPECT_EQ(buffer.rewards()(i, 0), 2.0f * i);
  EXPECT_THROW(
      buffer.relabel([](const Matrix& obs, const Matrix&, Matrix& r) { r = Matrix::Zero(obs.rows(), 2); }),
      std::invalid_argument);
}

TEST(ReplayBufferTest, CheckpointRoundTripAndErrors) {
  const std::string path = ::testing::TempDir() + "replay_test.ckpt";
  ReplayBuffer buffer(2, 1, 50);
  fill(buffer, 30);
  buffer.save(path);
  ReplayBuffer loaded(2, 1, 50);
  loaded.load(path);
  EXPECT_EQ(loaded.size(), 30);
  EXPECT_EQ(Matrix(loaded.observations()), Matrix(buffer.observations()));
  EXPECT_EQ(Matrix(loaded.rewards()), Matrix(buffer.rewards()));
  Batch a, b;
  buffer.gather({29}, a);
  loaded.gather({29}, b);
  EXPECT_EQ(a.not_done_no_max, b.not_done_no_max);
  loaded.add(vec({1, 1}), vec({1}), 0, vec({1, 1}), false, false);  // continues after the loaded rows
  EXPECT_EQ(loaded.size(), 31);

  ReplayBuffer wrong_dims(3, 1, 50);
  EXPECT_THROW(wrong_dims.load(path), std::runtime_error);
  ReplayBuffer too_small(2, 1, 10);
  EXPECT_THROW(too_small.load(path), std::runtime_error);
  {
    std::ofstream truncate(path, std::ios::binary | std::ios::in | std::ios::out);
    truncate.seekp(60);
    truncate.put('\x7f');
  }
  EXPECT_THROW(loaded.load(path), std::runtime_error);
  std::remove(path.c_str());
}

}  // namespace
}  // namespace surf::rl
