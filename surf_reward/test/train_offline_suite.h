// The TrainOffline test suite's fixture, shared by the files of surf_reward_train_offline_test: one fixture bag of
// real walker-walk data, written once per suite. A named namespace: gtest requires one fixture class per suite.
#pragma once

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "bag_dataset.h"
#include "offline_trainer.h"
#include "train_offline_fixture.h"

namespace surf_reward::test {

class TrainOffline : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    fixture_ = new Fixture(make_fixture());
    dir_ = scratch_folder("suite");
    bag_ = dir_ + "/run.bag";
    write_bag(bag_, *fixture_);
  }
  static void TearDownTestSuite() {
    delete fixture_;
    if (std::getenv("SURF_KEEP_TEST_FILES"))  // e.g. to run the tool on the fixture bag by hand
      std::printf("kept %s\n", dir_.c_str());
    else
      std::filesystem::remove_all(std::filesystem::path(dir_).parent_path());
  }
  static BagDataset read(const std::vector<std::string>& bags) {
    return BagDataset::read(bags, {false, 2.0});
  }
  // The message of the exception `f` throws ("" if none).
  template <typename F>
  static std::string error_of(F&& f) {
    try {
      f();
    } catch (const std::exception& e) {
      return e.what();
    }
    return "";
  }
  inline static Fixture* fixture_ = nullptr;
  inline static std::string dir_, bag_;
};

inline OfflineTrainerOptions quiet_options(OfflineMethod method, int folds) {
  OfflineTrainerOptions o;
  o.method = method;
  o.folds = folds;
  o.verbose = false;
  return o;
}

}  // namespace surf_reward::test
