// Fixture bags for the train_offline tests, made from real core data: walker-walk episodes with uniform
// random actions (true rewards from the task), queries cut by EpisodeStore::sample_pairs and converted with
// to_query_msg, oracle labels (ScriptedTeacher), recorded on the topics of the bag contract.
#pragma once

#include <surf_msgs/PreferenceLabel.h>
#include <surf_msgs/SegmentPairQuery.h>
#include <surf_msgs/Transition.h>

#include <cstdint>
#include <string>
#include <vector>

#include "surf/loop/experiment_config.h"
#include "surf/reward/segment_pairs.h"
#include "surf/teacher/preference.h"

namespace surf_reward::test {

struct FixtureOptions {
  std::string method =
      "surf";        // the recorded run's: surf -> 60-step segments judged on 5+50, pebble -> 50 on 0+50
  int episodes = 3;  // complete walker-walk episodes (1000 steps)
  int partial_steps = 100;  // steps of a last, unfinished episode (dropped by the reader)
  int queries = 200;
  int per_round = 20;
  uint64_t seed = 3;
};

struct Fixture {
  surf::ExperimentConfig config;
  std::string config_text;  // the /surf/config message
  std::vector<surf_msgs::Transition> transitions;
  std::vector<surf_msgs::SegmentPairQuery> queries;  // query_id = 1000 + index
  std::vector<surf_msgs::PreferenceLabel> labels;    // one per query: oracle, then the changes below
  surf::reward::SegmentPairs pairs;                  // the queries as cut (index = query_id - 1000)
  std::vector<surf::teacher::Preference> oracle;     // the oracle's answer per query
};

// Queries 0, 1, 2 are labelled SKIP, 3 and 4 EQUAL; query 5 is sent twice (same choice); the last two queries
// have no label; query 6 is a human-teacher query (no true rewards).
Fixture make_fixture(const FixtureOptions& options = {});

struct BagContents {
  bool config = true, queries = true, labels = true, transitions = true;
};
void write_bag(const std::string& path, const Fixture& fixture, const BagContents& contents = {});

// A per-test scratch folder under /tmp (created empty).
std::string scratch_folder(const std::string& name);

// A file's bytes ("" if missing).
std::string file_text(const std::string& path);
// Runs a shell command; returns its exit code and puts stdout + stderr (through the file `log`) in `output`.
int run(const std::string& command, std::string& output, const std::string& log);

}  // namespace surf_reward::test
