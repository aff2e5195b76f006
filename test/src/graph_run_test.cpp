// A smoke experiment through the split ROS graph (experiment.launch graph:=true): it ends by itself, its bag holds
// every topic of the run with counts that agree with what the run did, and - the determinism test - the same
// configuration run in one process (surf_run) ends with byte-identical agent and reward-model checkpoints and
// the same evaluation returns (graph_surf: and the same dataset export as the in-process run's data log).
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <rosgraph_msgs/Log.h>
#include <surf_msgs/CoverageModel.h>
#include <surf_msgs/ExperimentStatus.h>
#include <surf_msgs/PixelFrame.h>
#include <surf_msgs/PreferenceLabel.h>
#include <surf_msgs/QueryRound.h>
#include <surf_msgs/RewardModel.h>
#include <surf_msgs/RewardLearnerProgress.h>
#include <surf_msgs/RewardLearnerStatus.h>
#include <surf_msgs/Transition.h>
#include <surf_msgs/rostest_main.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "graph_export_check.h"

namespace {

std::string param(const std::string& name) {
  std::string value;
  ros::NodeHandle p("~");
  if (!p.getParam(name, value)) ADD_FAILURE() << "missing test parameter ~" << name;
  return value;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// The mean_return column of an eval.csv, as written (same formatting on both sides).
std::vector<std::string> eval_returns(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> out;
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::stringstream row(line);
    std::string step, mean;
    std::getline(row, step, ',');
    std::getline(row, mean, ',');
    out.push_back(step + ":" + mean);
  }
  return out;
}

TEST(GraphRun, EndsByItselfWithACompleteBagAndTheInProcessResult) {
  const std::string folder = param("run_folder"), method = param("method");
  const bool preferences = method != "sac";
  // A pixel run learns its reward inside agent_node (~learner: agent_node): no reward_node, queries or labels.
  std::string learner = "reward_node";
  ros::NodeHandle("~").getParam("learner", learner);
  const bool remote_learner = preferences && learner == "reward_node";
  ros::NodeHandle nh;
  std::mutex mutex;
  surf_msgs::ExperimentStatus last;
  auto status_sub = nh.subscribe<surf_msgs::ExperimentStatus>("/surf/status", 100, [&](const auto& m) {
    std::lock_guard<std::mutex> l(mutex);
    last = *m;
  });
  // Progress inside the rounds (issue 22): (round, stage) pairs reward_node reported.
  std::set<std::pair<uint32_t, uint8_t>> progress_seen;
  auto progress_sub = nh.subscribe<surf_msgs::RewardLearnerProgress>(
      "/surf/learner_progress", 100, [&](const surf_msgs::RewardLearnerProgress::ConstPtr& m) {
        std::lock_guard<std::mutex> l(mutex);
        progress_seen.insert({m->feedback_round, m->stage});
      });
  // PPE's EXT: the agent's refusals of malformed CoverageModel messages (test/scripts/coverage_fuzz_node.py).
  std::vector<std::string> coverage_refusals;
  auto rosout_sub = nh.subscribe<rosgraph_msgs::Log>("/rosout", 1000, [&](const rosgraph_msgs::Log::ConstPtr& m) {
    if (m->name != "/agent_node" || m->msg.find("refused a CoverageModel") == std::string::npos) return;
    std::lock_guard<std::mutex> l(mutex);
    coverage_refusals.push_back(m->msg);
  });
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(400.0);
  while (ros::WallTime::now() < deadline) {
    {
      std::lock_guard<std::mutex> l(mutex);
      if (last.finished) break;
    }
    ros::WallDuration(0.1).sleep();
  }
  surf_msgs::ExperimentStatus status;
  {
    std::lock_guard<std::mutex> l(mutex);
    status = last;
  }
  ASSERT_TRUE(status.finished) << "the graph run did not finish in time";
  EXPECT_EQ(status.method, method);
  EXPECT_EQ(status.step, status.total_steps);

  // The bag is complete once the agent has stopped its recorder (right after the final status).
  namespace fs = std::filesystem;
  std::map<std::string, int> counts;
  std::vector<uint64_t> steps;
  std::vector<surf_msgs::PreferenceLabel> labels;
  std::set<uint32_t> rounds, versions;  // a restarted reward node publishes its latched round and model again
  std::set<uint32_t> coverage_versions;  // reward_node's CoverageModel messages (ppe.morse)
  std::map<uint32_t, std::vector<surf_msgs::QueryRound>> round_msgs;  // every recorded publication of a round
  int frame_size = 0;  // observation = pixels: the frames' side
  ros::NodeHandle("~").param("frame_size", frame_size, 0);
  std::vector<std::string> frame_problems;
  int reset_frames = 0;
  uint64_t next_frame_step = 0;  // frames come in step order: a reset frame at step s, then s + 1, ...
  while (ros::WallTime::now() < deadline) {
    frame_problems.clear();
    reset_frames = 0;
    next_frame_step = 0;
    counts.clear();
    steps.clear();
    labels.clear();
    rounds.clear();
    versions.clear();
    coverage_versions.clear();
    round_msgs.clear();
    if (fs::exists(folder + "/run.bag") && !fs::exists(folder + "/run.bag.active")) {
      try {
        rosbag::Bag bag(folder + "/run.bag", rosbag::bagmode::Read);
        for (const auto& m : rosbag::View(bag)) {
          ++counts[m.getTopic()];
          if (auto t = m.instantiate<surf_msgs::Transition>()) steps.push_back(t->step);
          if (auto l = m.instantiate<surf_msgs::PreferenceLabel>()) labels.push_back(*l);
          if (auto f = m.instantiate<surf_msgs::PixelFrame>()) {
            const uint32_t side = static_cast<uint32_t>(frame_size);
            if (f->image.width != side || f->image.height != side || f->image.encoding != "rgb8" ||
                f->image.data.size() != 3u * side * side)
              frame_problems.push_back("frame at step " + std::to_string(f->step) + " is " +
                                       std::to_string(f->image.width) + "x" + std::to_string(f->image.height) + " " +
                                       f->image.encoding);
            if (f->agent_step == 0) {
              ++reset_frames;
              if (f->step != next_frame_step) frame_problems.push_back("reset frame at step " + std::to_string(f->step));
            } else if (f->step != ++next_frame_step) {
              frame_problems.push_back("frame of step " + std::to_string(f->step) + " after step " +
                                       std::to_string(next_frame_step - 1));
              next_frame_step = f->step;
            }
          }
          if (auto q = m.instantiate<surf_msgs::QueryRound>()) {
            rounds.insert(q->feedback_round);
            round_msgs[q->feedback_round].push_back(*q);
          }
          if (auto r = m.instantiate<surf_msgs::RewardModel>()) versions.insert(r->version);
          if (auto c = m.instantiate<surf_msgs::CoverageModel>(); c && m.getCallerId() == "/reward_node") {
            EXPECT_GT(c->iterations, 0) << "coverage model " << c->model_version << " untrained";
            coverage_versions.insert(c->model_version);
          }
        }
        break;
      } catch (const rosbag::BagException&) {
      }
    }
    ros::WallDuration(0.2).sleep();
  }
  // The end of the run: the plot and the summary in the run folder (the summary is written last).
  while (ros::WallTime::now() < deadline && !fs::exists(folder + "/summary.txt")) ros::WallDuration(0.2).sleep();
  EXPECT_TRUE(fs::exists(folder + "/learning_curve.png"));
  EXPECT_NE(read_file(folder + "/summary.txt").find(" " + method + " seed "), std::string::npos);
  EXPECT_EQ(read_file(folder + "/summary.txt").rfind("== run finished: ", 0), 0u);
  if (remote_learner) {
    std::lock_guard<std::mutex> l(mutex);
    using P = surf_msgs::RewardLearnerProgress;
    for (uint32_t round : {0u, 1u}) {
      EXPECT_TRUE(progress_seen.count({round, P::STAGE_TEACHER})) << "no teacher progress in round " << round;
      EXPECT_TRUE(progress_seen.count({round, P::STAGE_TRAINING})) << "no training progress in round " << round;
    }
  }
  int expected_frames = 0;  // observation = pixels with record_frames: a reset frame per episode, one per step
  ros::NodeHandle("~").param("frames", expected_frames, 0);
  EXPECT_EQ(counts["/surf/frames"], expected_frames);
  if (expected_frames > 0) {
    EXPECT_EQ(reset_frames, expected_frames - int(status.total_steps)) << "one reset frame per episode";
    EXPECT_EQ(next_frame_step, status.total_steps);
    for (const auto& p : frame_problems) ADD_FAILURE() << p;
  }
  EXPECT_EQ(counts["/surf/config"], 1);
  EXPECT_EQ(counts["/surf/evaluation"], 3);
  EXPECT_GE(counts["/surf/status"], 2);
  EXPECT_GT(counts["/tf"], 100);
  EXPECT_EQ(counts["/clock"], 0);  // not recorded: rosbag play makes its own clock, and each one woke the agent
  ASSERT_EQ(steps.size(), status.total_steps) << "every transition once, in order";
  for (size_t i = 0; i < steps.size(); ++i) ASSERT_EQ(steps[i], i);
  if (remote_learner) {
    EXPECT_EQ(rounds, (std::set<uint32_t>{0, 1}));                // rounds at 1000 and 2000
    EXPECT_EQ(counts["/surf/feedback_round"], 2);
    EXPECT_EQ(versions, (std::set<uint32_t>{0, 1, 2}));           // the untrained one and one per round
    bool coverage = false;  // ppe.morse: a Morse network with each trained reward model
    ros::NodeHandle("~").param("coverage_models", coverage, false);
    const std::set<uint32_t> expected_coverage = coverage ? std::set<uint32_t>({1, 2}) : std::set<uint32_t>();
    EXPECT_EQ(coverage_versions, expected_coverage);
    std::set<uint64_t> labelled_ids;  // a restarted reward node publishes its latest round's labels again
    for (const auto& l : labels) labelled_ids.insert(l.query_id);
    EXPECT_EQ(int(labelled_ids.size()), int(status.labelled_feedback));  // the oracle labels all: no skips
    EXPECT_EQ(status.labelled_feedback, 20u);
    EXPECT_GE(counts["/surf/learner_status"], 2);
    for (const auto& l : labels) EXPECT_EQ(l.teacher_kind, surf_msgs::PreferenceLabel::TEACHER_SCRIPTED);
    // Every query carries the simulator state of each step (for a human teacher's rendering), and a round
    // published again by a restarted reward node has the same segments, states included (they come back
    // from its per-episode state files, not from the journal).
    for (const auto& [round, msgs] : round_msgs) {
      for (const auto& q : msgs.front().queries)
        for (const auto* segment : {&q.first, &q.second}) {
          ASSERT_EQ(segment->states.size(), segment->steps) << "round " << round << " query " << q.query_id;
          ASSERT_FALSE(segment->states.front().qpos.empty()) << "round " << round << " query " << q.query_id;
        }
      for (size_t k = 1; k < msgs.size(); ++k) {
        ASSERT_EQ(msgs[k].queries.size(), msgs[0].queries.size()) << "round " << round;
        for (size_t i = 0; i < msgs[0].queries.size(); ++i) {
          EXPECT_EQ(msgs[k].queries[i].query_id, msgs[0].queries[i].query_id);
          EXPECT_TRUE(msgs[k].queries[i].first == msgs[0].queries[i].first &&
                      msgs[k].queries[i].second == msgs[0].queries[i].second)
              << "round " << round << " was published again with other segments (query " << i << ")";
        }
      }
    }
    // The journal holds no states: they are in one file per episode still in the store (smoke: 3 walker episodes).
    if (fs::exists(folder + "/reward_node.journal")) {
      int files = 0;
      for (const auto& e : fs::directory_iterator(folder + "/reward_node.journal.states")) files += e.path().extension() == ".states";
      int episodes = 3;  // smoke: 3000 steps of 1000-step episodes (the test may say otherwise)
      ros::NodeHandle("~").param("episodes", episodes, 3);
      EXPECT_EQ(files, episodes) << "one state file per episode";
      EXPECT_LT(fs::file_size(folder + "/reward_node.journal"), 3000u * 600u) << "the journal still carries states?";
    }
    bool republished_checked = false;
    if (ros::NodeHandle("~").getParam("expect_round_republished", republished_checked) && republished_checked) {
      size_t most = 0;
      for (const auto& [round, msgs] : round_msgs) most = std::max(most, msgs.size());
      EXPECT_GE(most, 2u) << "no round was published again: the restart's states were not checked";
    }
  } else if (preferences && learner == "agent_node_teacher") {
    // A pixel run answered by an outside teacher (test/scripts/pixel_teacher_node.py, or scripted_teacher_node with
    // ~teacher_kind scripted): agent_node's queries and
    // the accepted labels are in the bag, every query with the simulator states of its steps; no reward model.
    EXPECT_EQ(counts["/surf/queries"], 2);
    EXPECT_EQ(counts["/surf/reward_model"], 0);
    std::string kind = "external";  // or scripted: the C++ scripted_teacher_node as the outside teacher
    ros::NodeHandle("~").getParam("teacher_kind", kind);
    std::set<uint64_t> labelled_ids;
    for (const auto& l : labels) {
      labelled_ids.insert(l.query_id);
      EXPECT_EQ(l.teacher_kind, kind == "scripted" ? surf_msgs::PreferenceLabel::TEACHER_SCRIPTED
                                                   : surf_msgs::PreferenceLabel::TEACHER_EXTERNAL);
    }
    EXPECT_EQ(labelled_ids.size(), 20u);
    EXPECT_EQ(*labelled_ids.begin(), 1u);
    EXPECT_EQ(*labelled_ids.rbegin(), 20u);
    EXPECT_EQ(status.labelled_feedback, 20u);
    for (const auto& [round, msgs] : round_msgs)
      for (const auto& q : msgs.front().queries)
        for (const auto* segment : {&q.first, &q.second}) {
          ASSERT_EQ(segment->states.size(), segment->steps) << "round " << round << " query " << q.query_id;
          ASSERT_FALSE(segment->states.front().qpos.empty()) << "round " << round << " query " << q.query_id;
          EXPECT_EQ(segment->true_reward.size(), segment->steps) << "this test lets agent_node send them";
        }
  } else {
    for (const char* t : {"/surf/queries", "/surf/labels", "/surf/reward_model"}) EXPECT_EQ(counts[t], 0) << t;
  }

  int expected_refusals = 0;
  if (ros::NodeHandle("~").getParam("expected_coverage_refusals", expected_refusals)) {
    std::lock_guard<std::mutex> l(mutex);
    EXPECT_EQ(int(coverage_refusals.size()), expected_refusals) << "each malformed CoverageModel refused once";
    for (const auto& why : coverage_refusals) EXPECT_NE(why.find(": coverage model "), std::string::npos) << why;
  }

  // The restart test: the teacher really died once (its marker), and still nothing was lost or refused.
  std::string marker;
  if (ros::NodeHandle("~").getParam("crash_marker", marker)) {
    EXPECT_TRUE(fs::exists(marker)) << "the teacher never crashed: the restart was not tested";
    EXPECT_EQ(status.labelled_feedback, 20u);
  }

  // The agent's final reward model is the learner's last one (asynchronous: it waited for the open round).
  bool final_check = false;
  if (ros::NodeHandle("~").getParam("final_model_is_the_learners", final_check) && final_check) {
    const std::string agent = read_file(folder + "/checkpoint/reward.ckpt");
    EXPECT_FALSE(agent.empty());
    EXPECT_TRUE(agent == read_file(folder + "/reward_node/reward.ckpt"))
        << "the agent ended with another reward model than reward_node's last";
  }

  // The offline trainer on this run's bag: it rebuilds the labels and trains a model a run folder can serve.
  if (remote_learner) {
    const std::string offline = folder + "_offline";
    // train_offline's methods are the reward-learning bases (a qpa run trains offline as pebble).
    std::string offline_method = method;
    ros::NodeHandle("~").getParam("offline_method", offline_method);
    const std::string train = std::string(TRAIN_OFFLINE_EXE) + " --bag " + folder + "/run.bag --method " +
                              offline_method + " --folds 2 --quiet --out " + offline + " > " + offline + ".log 2>&1";
    EXPECT_EQ(std::system(train.c_str()), 0) << train;
    EXPECT_TRUE(fs::exists(offline + "/checkpoint/reward.ckpt"));
    EXPECT_NE(read_file(offline + "/train_offline.json").find("\"labels\": 20"), std::string::npos);
  }

  // Determinism: the same configuration in one process (not for the asynchronous schedule, which depends on timing).
  std::string inprocess_args;
  if (!ros::NodeHandle("~").getParam("inprocess_args", inprocess_args)) return;
  const std::string reference = folder + "_inprocess";
  // compare_export: the in-process run also writes its data log, whose export must be the bag's (below).
  bool compare_export = false;
  ros::NodeHandle("~").getParam("compare_export", compare_export);
  const std::string command = std::string(SURF_RUN_EXE) + " " + inprocess_args + " --out " + reference +
                              (compare_export ? " --record-data" : "") + " --progress-every 0 > " + reference +
                              ".log 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
  EXPECT_EQ(eval_returns(folder + "/eval.csv"), eval_returns(reference + "/eval.csv"));
  EXPECT_EQ(eval_returns(folder + "/eval.csv").size(), 3u);
  EXPECT_TRUE(read_file(folder + "/checkpoint/agent.ckpt") == read_file(reference + "/checkpoint/agent.ckpt"))
      << "the SAC agents differ after the run";
  if (preferences) {
    EXPECT_TRUE(read_file(folder + "/checkpoint/reward.ckpt") == read_file(reference + "/checkpoint/reward.ckpt"))
        << "the reward models differ after the run";
  }
  if (compare_export) expect_same_exports(folder, reference);
  // The agent's other files (e.g. EXT's behaviour.ckpt: its stream drew as often as in process).
  std::string agent_files;
  ros::NodeHandle("~").getParam("agent_files", agent_files);
  std::istringstream agent_names(agent_files);
  for (std::string name; agent_names >> name;) {
    const std::string graph_file = read_file(folder + "/checkpoint/" + name);
    EXPECT_FALSE(graph_file.empty()) << name << " missing in checkpoint/";
    EXPECT_TRUE(graph_file == read_file(reference + "/checkpoint/" + name)) << name << " differs after the run";
  }
  // Learner files that live only in reward_node's folder (e.g. PPE's morse.ckpt), against the in-process run's.
  std::string reward_node_files;
  ros::NodeHandle("~").getParam("reward_node_files", reward_node_files);
  std::istringstream names(reward_node_files);
  for (std::string name; names >> name;) {
    const std::string graph_file = read_file(folder + "/reward_node/" + name);
    EXPECT_FALSE(graph_file.empty()) << name << " missing in reward_node/";
    EXPECT_TRUE(graph_file == read_file(reference + "/checkpoint/" + name)) << name << " differs after the run";
  }
}

}  // namespace

int main(int argc, char** argv) { return surf_msgs::rostest_main(argc, argv, "graph_run_test", 1); }
