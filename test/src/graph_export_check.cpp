#include "graph_export_check.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "dataset_h5.h"

namespace {

surf_reward::RecordedRun exported(const std::string& folder, const std::string& out) {
  std::filesystem::remove(out);
  const std::string command =
      std::string(EXPORT_DATASET_EXE) + " --run " + folder + " --out " + out + " --quiet > " + out + ".log 2>&1";
  EXPECT_EQ(std::system(command.c_str()), 0) << command;
  const surf_reward::RecordedRuns runs = surf_reward::read_dataset_h5(out);
  EXPECT_EQ(runs.runs.size(), 1u) << out;
  return runs.runs.empty() ? surf_reward::RecordedRun() : runs.runs.front();
}

// train_offline's fp32 SURF model from `source` ("--bag FILE" or "--dataset FILE"), as bytes.
std::string trained(const std::string& source, const std::string& out) {
  std::filesystem::remove_all(out);
  const std::string command = std::string(TRAIN_OFFLINE_EXE) + " " + source +
                              " --method surf --folds 0 --precision fp32 --quiet --out " + out + " > " + out +
                              ".log 2>&1";
  EXPECT_EQ(std::system(command.c_str()), 0) << command;
  std::ifstream in(out + "/checkpoint/reward.ckpt", std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

bool same_segment(const surf_msgs::Segment& a, const surf_msgs::Segment& b) {
  return a.episode == b.episode && a.start_step == b.start_step && a.steps == b.steps;
}

}  // namespace

void expect_same_exports(const std::string& graph, const std::string& inprocess) {
  const surf_reward::RecordedRun g = exported(graph, graph + "_bag.h5");
  const surf_reward::RecordedRun p = exported(inprocess, inprocess + "_log.h5");
  EXPECT_EQ(g.steps.size(), 3000u);
  ASSERT_EQ(g.steps.size(), p.steps.size());
  int differing = 0;
  for (const auto& [step, s] : g.steps) {
    const auto it = p.steps.find(step);
    const bool same = it != p.steps.end() && it->second.episode == s.episode &&
                      it->second.episode_step == s.episode_step && it->second.obs == s.obs &&
                      it->second.action == s.action && it->second.true_reward == s.true_reward;
    if (!same && differing++ == 0) ADD_FAILURE() << "step " << step << " differs between the exports";
  }
  EXPECT_EQ(differing, 0) << "steps differ";
  EXPECT_EQ(g.queries.size(), 20u);
  ASSERT_EQ(g.queries.size(), p.queries.size());
  for (const auto& [id, q] : g.queries) {
    ASSERT_TRUE(p.queries.count(id)) << "query " << id << " only in the bag's export";
    const auto& a = q.query;
    const auto& b = p.queries.at(id).query;
    EXPECT_TRUE(a.feedback_round == b.feedback_round && same_segment(a.first, b.first) &&
                same_segment(a.second, b.second) && a.label_window_start == b.label_window_start &&
                a.label_window_steps == b.label_window_steps)
        << "query " << id << " has other origins in process";
  }
  ASSERT_EQ(g.labels.size(), p.labels.size());
  for (const auto& [id, l] : g.labels) {
    ASSERT_TRUE(p.labels.count(id)) << "label of query " << id << " only in the bag's export";
    EXPECT_EQ(int(l.label.choice), int(p.labels.at(id).label.choice)) << "query " << id;
  }
  ASSERT_EQ(g.reward_models.size(), p.reward_models.size());
  for (const auto& [version, m] : g.reward_models) {
    ASSERT_TRUE(p.reward_models.count(version)) << "model version " << version;
    const auto& n = p.reward_models.at(version);
    EXPECT_TRUE(m.fnv1a == n.fnv1a && m.bytes == n.bytes && m.step == n.step && m.feedback_round == n.feedback_round)
        << "reward-model version " << version << " differs in process";
  }
  // And the same model trained offline (fp32 SURF) from the bag and from the in-process export.
  const std::string from_bag = trained("--bag " + graph + "/run.bag", graph + "_offline_bag");
  EXPECT_FALSE(from_bag.empty());
  EXPECT_TRUE(from_bag == trained("--dataset " + inprocess + "_log.h5", inprocess + "_offline_log"))
      << "train_offline's model from the in-process export differs from the bag's";
}
