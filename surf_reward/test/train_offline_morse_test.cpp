// train_offline with ppe.morse (issue 18): PPE's Morse coverage net trained from a bag, in the output folder.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "surf/loop/experiment_config.h"
#include "surf/loop/ppe_coverage.h"
#include "surf/tasks/task.h"
#include "train_offline_suite.h"

namespace surf_reward::test {
namespace {

// ppe.morse (issue 18): the output folder also holds PPE's Morse coverage net, trained on every labelled
// pair's steps for as many Adam steps as the recording learner would have taken; its checkpoint loads back to
// the same net.
TEST_F(TrainOffline, TrainsTheMorseCoverageNetWithPpeMorse) {
  const BagDataset data = read({bag_});
  const std::vector<std::string> settings = {"reward.pebble_epochs=2", "ppe.morse=true", "ppe.iterations=20"};
  const auto config = training_config(data.config(), OfflineMethod::kPebble, settings, "fp32", 5);
  OfflineTrainer trainer(data, config, quiet_options(OfflineMethod::kPebble, 0));
  const auto report = trainer.run();
  const int per_round = config.feedback.per_round;
  EXPECT_EQ(report.morse_trainings, (report.labelled_pairs + per_round - 1) / per_round);
  EXPECT_EQ(report.morse.iterations, 20);
  // Coverage means low uncertainty on the labelled steps, high on the same states with uniform actions.
  EXPECT_LT(report.morse.positive_uncertainty, report.morse.negative_uncertainty);
  EXPECT_LT(report.morse.last_loss, report.morse.first_loss);
  const std::string out = dir_ + "/out_morse";
  trainer.write(out, report, {bag_});

  const auto loaded = surf::load_resolved_config(out + "/config.yaml");
  EXPECT_TRUE(loaded.ppe.morse);
  const auto spec = surf::make_task(loaded.task)->spec();
  surf::PpeCoverage coverage(loaded, spec.obs_dim, spec.action_dim, 1);
  coverage.load(out + "/checkpoint/morse.ckpt");
  const surf::reward::Matrix steps = surf::reward::MorseNetwork::labelled_steps(data.pairs()).topRows(200);
  surf::reward::MorseNetwork again(coverage.morse());
  OfflineTrainer same(data, config, quiet_options(OfflineMethod::kPebble, 0));
  const auto report_same = same.run();
  EXPECT_EQ(report_same.morse.last_loss, report.morse.last_loss);  // deterministic per seed
  const std::string out_same = dir_ + "/out_morse_same";
  same.write(out_same, report_same, {bag_});
  surf::PpeCoverage coverage_same(loaded, spec.obs_dim, spec.action_dim, 2);
  coverage_same.load(out_same + "/checkpoint/morse.ckpt");
  surf::reward::MorseNetwork again_same(coverage_same.morse());
  EXPECT_EQ(again.uncertainty(steps), again_same.uncertainty(steps));
  EXPECT_EQ(again.iterations_trained(), int64_t(report.morse_trainings) * 20);

  std::ifstream json(out + "/train_offline.json");
  std::stringstream text;
  text << json.rdbuf();
  EXPECT_NE(text.str().find("\"morse_iterations\": 20"), std::string::npos) << text.str();

  // Without ppe.morse: no net, no file, no keys.
  OfflineTrainer plain(
      data, training_config(data.config(), OfflineMethod::kPebble, {"reward.pebble_epochs=2"}, "fp32", 5),
      quiet_options(OfflineMethod::kPebble, 0));
  const auto plain_report = plain.run();
  EXPECT_EQ(plain_report.morse_trainings, 0);
  plain.write(dir_ + "/out_plain", plain_report, {bag_});
  EXPECT_FALSE(std::ifstream(dir_ + "/out_plain/checkpoint/morse.ckpt").good());
}

}  // namespace
}  // namespace surf_reward::test
