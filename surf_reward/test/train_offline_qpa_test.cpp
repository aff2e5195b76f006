// train_offline --method qpa (issue 18): QPA's reward learning on a recorded run of another method, with the
// shipped experiment.yaml's qpa preset (its crops, its iteration schedule, an ensemble of 1).
#include <gtest/gtest.h>

#include "surf/loop/algorithm_configs.h"
#include "surf/loop/experiment_config.h"
#include "surf/reward/reward_update.h"
#include "train_offline_suite.h"

namespace surf_reward::test {
namespace {

TEST_F(TrainOffline, QpaTrainsWithTheShippedQpaPresetOnARunOfAnotherMethod) {
  const BagDataset data = read({bag_});
  ASSERT_NE(data.config().method, "qpa");
  EXPECT_EQ(parse_offline_method("qpa"), OfflineMethod::kQpa);
  EXPECT_EQ(to_string(OfflineMethod::kQpa), "qpa");

  // The preset's values, then the overrides (here a short schedule for the test).
  const auto config = training_config(data.config(), OfflineMethod::kQpa, {"qpa.update=50"}, "fp32", 5);
  const auto shipped = surf::load_experiment_config(surf::default_experiment_config_path(), "fast",
                                                    {"task=" + data.config().task, "method=qpa"});
  EXPECT_EQ(config.method, "qpa");
  EXPECT_EQ(config.learner_method(), "pebble");
  EXPECT_TRUE(config.qpa.augmentation);
  EXPECT_TRUE(config.qpa.schedule);
  EXPECT_EQ(config.qpa.update, 50);
  EXPECT_EQ(config.qpa.crops, shipped.qpa.crops);
  EXPECT_EQ(config.reward.ensemble, 1);
  EXPECT_EQ(config.feedback.pool, shipped.feedback.pool);
  EXPECT_EQ(config.seed, 5u);
  EXPECT_EQ(config.reward.batch, data.config().reward.batch);  // the recorded run's other values stay

  OfflineTrainer a(data, config, quiet_options(OfflineMethod::kQpa, 0));
  const OfflineReport ra = a.run();
  EXPECT_EQ(ra.method, "qpa");
  EXPECT_EQ(a.model().size(), 1);
  // QPA's schedule: ceil(update * labelled / batch) Adam steps, fewer only by its early stop.
  const int64_t planned =
      surf::reward::surf_iterations(50, data.judged_pairs().size(), config.reward.batch);
  EXPECT_GT(ra.final_update.steps, 0);
  EXPECT_LE(ra.final_update.steps, planned);
  if (ra.final_update.steps < planned) {
    EXPECT_GE(ra.final_update.accuracy, config.qpa.stop_accuracy);
  }
  EXPECT_GT(ra.agreement, 0.5);
  // Deterministic per seed; another seed, another model.
  OfflineTrainer b(data, config, quiet_options(OfflineMethod::kQpa, 0));
  b.run();
  const auto features = data.pairs().first.topRows(120);
  EXPECT_EQ(a.model().predict(features), b.model().predict(features));
  OfflineTrainer c(data, training_config(data.config(), OfflineMethod::kQpa, {"qpa.update=50"}, "fp32", 6),
                   quiet_options(OfflineMethod::kQpa, 0));
  c.run();
  EXPECT_NE(a.model().predict(features), c.model().predict(features));
  // Without the crops it is another training: they are applied.
  OfflineTrainer plain(data,
                       training_config(data.config(), OfflineMethod::kQpa,
                                       {"qpa.update=50", "qpa.augmentation=false"}, "fp32", 5),
                       quiet_options(OfflineMethod::kQpa, 0));
  plain.run();
  EXPECT_NE(a.model().predict(features), plain.model().predict(features));
}

// A Meta-world run's qpa preset turns the iteration schedule off for PEBBLE's epochs (tasks.<task>.methods.qpa),
// as a qpa run on that task trains.
TEST_F(TrainOffline, QpaPresetOnAMetaworldConfigTakesTheTaskRefinement) {
  const std::string path = surf::default_experiment_config_path();
  const auto surf_run = surf::load_experiment_config(path, "fast", {"task=mw-window-open", "method=surf"});
  const auto qpa_run = surf::load_experiment_config(path, "fast", {"task=mw-window-open", "method=qpa"});
  const auto offline = surf::with_method_preset(surf_run, "qpa", path);
  EXPECT_EQ(offline.method, "qpa");
  EXPECT_FALSE(offline.qpa.schedule);
  EXPECT_FALSE(surf::uses_iteration_walk(offline));
  EXPECT_EQ(offline.reward.pebble_epochs, qpa_run.reward.pebble_epochs);
  EXPECT_EQ(offline.feedback.pool, qpa_run.feedback.pool);
  EXPECT_EQ(offline.qpa.augmentation, qpa_run.qpa.augmentation);
  EXPECT_EQ(offline.reward.ensemble, 1);
  EXPECT_THROW(surf::with_method_preset(surf_run, "surf", path), std::invalid_argument);

  // The run's preset keeps its values for keys the method preset sets too: smoke's pebble_epochs and qpa.update.
  for (const std::string task : {"mw-window-open", "walker-walk"}) {
    const auto smoke_surf = surf::load_experiment_config(path, "smoke", {"task=" + task, "method=surf"});
    const auto smoke_qpa = surf::load_experiment_config(path, "smoke", {"task=" + task, "method=qpa"});
    const auto smoke_offline = surf::with_method_preset(smoke_surf, "qpa", path);
    EXPECT_EQ(smoke_offline.reward.pebble_epochs, smoke_qpa.reward.pebble_epochs) << task;
    EXPECT_EQ(smoke_offline.qpa.update, smoke_qpa.qpa.update) << task;
    EXPECT_EQ(smoke_offline.qpa.schedule, smoke_qpa.qpa.schedule) << task;
    EXPECT_EQ(smoke_offline.feedback.pool, smoke_qpa.feedback.pool) << task;
    EXPECT_EQ(smoke_offline.to_yaml(), smoke_qpa.to_yaml()) << task;
  }
}

}  // namespace
}  // namespace surf_reward::test
