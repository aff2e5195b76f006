// The frame-replay memory forecast of a pixel run (surf/loop/memory_forecast.h): entries now and at the end
// (capacity-bound), the bytes per entry of the replay itself, MemAvailable parsing, and a warning exactly when
// the growth and the margin exceed what is available.
#include <gtest/gtest.h>

#include <unistd.h>

#include <fstream>
#include <string>

#include "surf/loop/experiment.h"
#include "surf/loop/experiment_config.h"
#include "surf/loop/memory_forecast.h"
#include "surf/rl/frame_replay.h"

namespace surf {
namespace {

// 32x32 frames and a tiny DrQ-v2 (as loop_pixel_run_test), 1000 agent steps, a replay of 600.
ExperimentConfig small_pixel_run() {
  return load_experiment_config(SURF_CONFIG_DEFAULT, "smoke",
                                {"task=walker-walk", "method=sac", "observation=pixels", "precision=fp32",
                                 "steps=1000", "schedule.seed_steps=100", "pixels.replay_capacity=600",
                                 "pixels.size=32", "pixels.filters=8", "pixels.feature_dim=8", "pixels.hidden=32",
                                 "pixels.batch=16", "pixels.shift_pad=2"});
}

TEST(MemoryForecast, CountsTheEntriesStillToComeAtTheReplaysOwnSize) {
  Experiment run(small_pixel_run());
  const ReplayMemoryForecast f = forecast_frame_replay(run);
  EXPECT_EQ(f.bytes_per_entry, rl::FrameReplay::bytes_per_entry(3, 32, 32, 6));  // walker: 6 actions
  EXPECT_EQ(f.entries_now, 0);
  EXPECT_EQ(f.entries_at_end, 600);  // the capacity, not the 1000 steps
  EXPECT_EQ(f.growth_bytes(), 600 * f.bytes_per_entry);
  for (int i = 0; i < 50; ++i) run.step();
  EXPECT_EQ(forecast_frame_replay(run).entries_now, 50);
}

TEST(MemoryForecast, AStateRunHasNoFrameReplay) {
  Experiment run(load_experiment_config(SURF_CONFIG_DEFAULT, "smoke", {"task=walker-walk", "precision=fp32"}));
  EXPECT_THROW(forecast_frame_replay(run), std::logic_error);
}

TEST(MemoryForecast, ReadsMemAvailableInKilobytes) {
  const std::string path = ::testing::TempDir() + "meminfo_" + std::to_string(getpid());
  std::ofstream(path) << "MemTotal:       24683520 kB\nMemFree:        18000000 kB\nMemAvailable:   17000000 kB\n";
  EXPECT_EQ(available_memory_bytes(path), size_t{17000000} * 1024);
  std::ofstream(path) << "MemTotal:       24683520 kB\n";
  EXPECT_EQ(available_memory_bytes(path), 0u);
  EXPECT_EQ(available_memory_bytes(path + ".missing"), 0u);
  EXPECT_GT(available_memory_bytes(), 0u);  // this machine's /proc/meminfo
}

TEST(MemoryForecast, WarnsExactlyWhenTheGrowthAndTheMarginExceedWhatIsAvailable) {
  ReplayMemoryForecast f;
  f.entries_now = 100;
  f.entries_at_end = 500100;
  f.bytes_per_entry = 21204;  // walker at 84x84: 10.6 GB to come
  const size_t growth = f.growth_bytes(), margin = size_t{3} << 30;
  EXPECT_EQ(replay_memory_warning(f, growth + margin, margin), "");
  const std::string warning = replay_memory_warning(f, growth + margin - 1, margin);
  EXPECT_NE(warning.find("10.6 GB"), std::string::npos) << warning;
  EXPECT_NE(warning.find("21204 B per agent step"), std::string::npos) << warning;
  EXPECT_EQ(replay_memory_warning(f, 0, margin), "");  // unknown: no warning
}

}  // namespace
}  // namespace surf
