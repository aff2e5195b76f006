// The shipped experiment.yaml resolves for every task and preset; overrides, typos and bad values are handled.
#include "surf/loop/experiment_config.h"

#include "surf/loop/algorithm_configs.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <stdexcept>

namespace surf {
namespace {

const std::string kShipped = SURF_CONFIG_DEFAULT;

TEST(ExperimentConfig, EveryShippedTaskAndPresetResolves) {
  for (const char* task : {"walker-stand", "walker-walk", "walker-run", "cheetah-run", "quadruped-walk", "quadruped-run"})
    for (const char* preset : {"paper", "fast", "smoke"}) {
      ExperimentConfig c;
      ASSERT_NO_THROW(c = load_experiment_config(kShipped, preset, {std::string("task=") + task})) << task << preset;
      EXPECT_EQ(c.task, task);
      EXPECT_EQ(c.preset, preset);
    }
}

TEST(ExperimentConfig, PaperValuesAndLayering) {
  const auto walker = load_experiment_config(kShipped, "paper", {});
  EXPECT_EQ(walker.task, "walker-walk");
  EXPECT_EQ(walker.sac.hidden, (std::vector<int>{1024, 1024}));
  EXPECT_EQ(walker.sac.batch, 1024);
  EXPECT_DOUBLE_EQ(walker.sac.lr, 5e-4);
  EXPECT_EQ(walker.feedback.budget, 100);
  EXPECT_EQ(walker.feedback.per_round, 10);
  EXPECT_EQ(walker.feedback.interval, 20000);
  EXPECT_DOUBLE_EQ(walker.surf.threshold, 0.99);
  EXPECT_DOUBLE_EQ(walker.surf.mu, 4);
  EXPECT_EQ(walker.surf.unlabelled_ratio, 100);

  // task section, then preset, then overrides
  const auto quad = load_experiment_config(kShipped, "fast", {"task=quadruped-walk", "sac.lr=3e-4"});
  EXPECT_EQ(quad.feedback.budget, 1000);
  EXPECT_EQ(quad.feedback.interval, 30000);
  EXPECT_EQ(quad.sac.hidden, (std::vector<int>{256, 256}));  // preset fast
  EXPECT_DOUBLE_EQ(quad.sac.lr, 3e-4);                       // override beats the task's 1e-4
  EXPECT_EQ(quad.steps, 1000000);
}

TEST(ExperimentConfig, OverridesParseYamlValues) {
  const auto c = load_experiment_config(
      kShipped, "paper", {"sac.hidden=[32, 16]", "surf.ssl=false", "method=pebble", "feedback.sampler=kcenter"});
  EXPECT_EQ(c.sac.hidden, (std::vector<int>{32, 16}));
  EXPECT_FALSE(c.surf.ssl);
  EXPECT_EQ(c.method, "pebble");
  EXPECT_EQ(c.feedback.sampler, "kcenter");
}

TEST(ExperimentConfig, ErrorsNameTheProblem) {
  auto message = [](const std::vector<std::string>& overrides, const std::string& preset = "paper") {
    try {
      load_experiment_config(kShipped, preset, overrides);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message({"feedback.budjet=5"}).find("feedback.budjet"), std::string::npos);
  EXPECT_NE(message({"method=ppo"}).find("method"), std::string::npos);
  EXPECT_NE(message({"task=humanoid-walk"}).find("humanoid-walk"), std::string::npos);
  EXPECT_NE(message({}, "huge").find("huge"), std::string::npos);
  EXPECT_NE(message({"sac.batch=many"}).find("sac.batch"), std::string::npos);
  EXPECT_NE(message({"surf.threshold=1.5"}).find("surf.threshold"), std::string::npos);
  EXPECT_NE(message({"nonsense"}).find("key=value"), std::string::npos);
  EXPECT_THROW(load_experiment_config("/nonexistent/experiment.yaml", "paper", {}), std::invalid_argument);
}

// tasks.<task>.methods: QPA's Meta-world reward path refines the qpa / ppe presets on the mw tasks only, after the
// task's own values and before the preset and overrides.
TEST(ExperimentConfig, TaskBlocksRefineMethodPresets) {
  const auto door = load_experiment_config(kShipped, "paper", {"task=mw-door-open", "method=qpa"});
  EXPECT_EQ(door.feedback.pool, 60);
  EXPECT_EQ(door.reward.pebble_epochs, 200);  // beats the task's 10
  EXPECT_FALSE(door.qpa.augmentation);
  EXPECT_FALSE(door.qpa.schedule);
  EXPECT_TRUE(door.qpa.hybrid_replay);  // the preset's, untouched
  EXPECT_EQ(door.reward.ensemble, 1);
  EXPECT_EQ(door.feedback.sampler, "uniform");
  const auto window_ppe = load_experiment_config(kShipped, "paper", {"task=mw-window-open", "method=ppe"});
  EXPECT_EQ(window_ppe.feedback.pool, 30);
  EXPECT_EQ(window_ppe.reward.pebble_epochs, 200);
  EXPECT_TRUE(window_ppe.ppe.morse);
  const auto window_pebble = load_experiment_config(kShipped, "paper", {"task=mw-window-open", "method=pebble"});
  EXPECT_EQ(window_pebble.feedback.pool, 100);
  EXPECT_EQ(window_pebble.reward.pebble_epochs, 10);
  const auto walker = load_experiment_config(kShipped, "paper", {"method=qpa"});
  EXPECT_EQ(walker.feedback.pool, 10);
  EXPECT_TRUE(walker.qpa.augmentation);
  const auto overridden =
      load_experiment_config(kShipped, "paper", {"task=mw-hammer", "method=qpa", "feedback.pool=5"});
  EXPECT_EQ(overridden.feedback.pool, 5);
  EXPECT_EQ(overridden.reward.pebble_epochs, 200);

  const std::string path = testing::TempDir() + "task_methods_experiment.yaml";
  auto message_with = [&](const std::string& methods_block) {
    std::ifstream in(kShipped);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::string anchor = "  walker-walk: {}\n";
    text.replace(text.find(anchor), anchor.size(), "  walker-walk:\n    methods: " + methods_block + "\n");
    std::ofstream(path) << text;
    try {
      load_experiment_config(path, "paper", {"method=qpa"});
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message_with("{sac: {lr: 1.0e-3}}").find("tasks.walker-walk.methods = 'sac'"), std::string::npos);
  EXPECT_NE(message_with("{qpa: {method: pebble}}").find("cannot set 'method'"), std::string::npos);
  EXPECT_NE(message_with("{qpa: {feedback: {poool: 3}}}").find("feedback.poool"), std::string::npos);
  EXPECT_NE(message_with("[qpa]").find("must be a mapping"), std::string::npos);
  std::remove(path.c_str());
}

TEST(ExperimentConfig, ResolvedYamlRoundTrips) {
  const auto c = load_experiment_config(kShipped, "smoke", {"method=sac"});
  const std::string text = c.to_yaml();
  EXPECT_NE(text.find("method: sac"), std::string::npos);
  EXPECT_NE(text.find("preset: smoke"), std::string::npos);
  // The resolved yaml, used as a defaults block, reproduces the same configuration.
  const std::string path = testing::TempDir() + "/resolved.yaml";
  {
    std::ofstream out(path);
    out << "defaults:\n";
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);)
      if (line.rfind("preset:", 0) != 0) out << "  " << line << "\n";
    out << "tasks:\n  " << c.task << ": {}\npresets:\n  smoke: {}\n";
  }
  const auto again = load_experiment_config(path, "smoke", {});
  EXPECT_EQ(again.to_yaml(), text);
  // A run's config.yaml (commit line + resolved yaml) reads back as the same configuration.
  {
    std::ofstream out(path);
    out << "# resolved\ncommit: abc123\n" << text;
  }
  EXPECT_EQ(load_resolved_config(path).to_yaml(), text);
  std::remove(path.c_str());
}

TEST(ExperimentConfig, SkipZeroGradientRowsIsAnOffByDefaultSpeedOption) {
  // reward.skip_zero_gradient_rows (ours): off in the shipped yaml, on by override, carried to SURF's update
  // and to the resolved yaml; a resolved configuration written before the key existed reads as off.
  const auto off = load_experiment_config(kShipped, "fast", {"method=surf"});
  EXPECT_FALSE(off.reward.skip_zero_gradient_rows);
  EXPECT_FALSE(surf_update_config(off, segment_geometry(off)).skip_zero_gradient_rows);
  const auto on = with_overrides(off, {"reward.skip_zero_gradient_rows=true"});
  EXPECT_TRUE(surf_update_config(on, segment_geometry(on)).skip_zero_gradient_rows);
  EXPECT_NE(on.to_yaml().find("skip_zero_gradient_rows: true"), std::string::npos);
  std::string old_text = off.to_yaml();
  const std::string key = "  skip_zero_gradient_rows: false\n";
  ASSERT_NE(old_text.find(key), std::string::npos);
  old_text.erase(old_text.find(key), key.size());
  const std::string path = testing::TempDir() + "/before_skip_rows.yaml";
  {
    std::ofstream out(path);
    out << "commit: abc123\n" << old_text;
  }
  EXPECT_EQ(load_resolved_config(path).to_yaml(), off.to_yaml());
  std::remove(path.c_str());
}

TEST(ExperimentConfig, OverridesOnAResolvedConfiguration) {
  const auto c = load_experiment_config(kShipped, "smoke", {"method=surf"});
  const auto o = with_overrides(c, {"surf.threshold=0.95", "reward.lr=1e-4", "method=pebble"});
  EXPECT_DOUBLE_EQ(o.surf.threshold, 0.95);
  EXPECT_DOUBLE_EQ(o.reward.lr, 1e-4);
  EXPECT_EQ(o.method, "pebble");
  EXPECT_EQ(o.preset, "smoke");
  // Everything else as it was.
  auto back = with_overrides(o, {"surf.threshold=" + std::to_string(c.surf.threshold),
                                 "reward.lr=" + std::to_string(c.reward.lr), "method=surf"});
  EXPECT_EQ(back.to_yaml(), c.to_yaml());
  EXPECT_EQ(with_overrides(c, {}).to_yaml(), c.to_yaml());
  // Unknown keys, malformed overrides and invalid values are errors.
  EXPECT_THROW(with_overrides(c, {"surf.treshold=0.9"}), std::invalid_argument);
  EXPECT_THROW(with_overrides(c, {"surf.threshold"}), std::invalid_argument);
  EXPECT_THROW(with_overrides(c, {"method=dqn"}), std::invalid_argument);
}

}  // namespace
}  // namespace surf
