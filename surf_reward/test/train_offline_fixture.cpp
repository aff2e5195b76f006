#include "train_offline_fixture.h"

#include <rosbag/bag.h>
#include <std_msgs/String.h>
#include <surf_msgs/QueryRound.h>
#include <surf_msgs/segment_geometry.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <map>

#include "bag_dataset.h"
#include "surf/common/rng.h"
#include "surf/loop/algorithm_configs.h"
#include "surf/reward/episode_store.h"
#include "surf/tasks/task.h"
#include "surf/teacher/scripted_teacher.h"
#include "surf_reward/message_conversion.h"

namespace surf_reward::test {

using surf::teacher::Preference;

Fixture make_fixture(const FixtureOptions& o) {
  Fixture f;
  f.config = surf::load_experiment_config(
      SURF_CONFIG_DEFAULT, "smoke",
      {"method=" + o.method, "precision=fp32", "seed=" + std::to_string(o.seed)});
  f.config_text = "commit: fixture\nrun_folder: /tmp/fixture-run\n" + f.config.to_yaml();
  auto task = surf::make_task(f.config.task);
  const auto spec = task->spec();
  surf::Rng rng(o.seed);
  surf::reward::EpisodeStore store(spec.obs_dim, spec.action_dim);
  uint64_t step = 0;
  for (int e = 0; e <= o.episodes; ++e) {
    const bool partial = e == o.episodes;
    Eigen::VectorXd obs = task->reset(rng.split());
    for (int t = 0; partial ? t < o.partial_steps : true; ++t) {
      Eigen::VectorXd action(spec.action_dim);
      for (int k = 0; k < spec.action_dim; ++k) action(k) = rng.uniform(-1.0, 1.0);
      const surf::StepResult r = task->step(action);
      surf_msgs::Transition m;
      m.episode = e;
      m.episode_step = t;
      m.step = step++;
      for (int k = 0; k < spec.obs_dim; ++k) m.obs.push_back(float(obs(k)));
      for (int k = 0; k < spec.action_dim; ++k) m.action.push_back(float(action(k)));
      for (int k = 0; k < spec.obs_dim; ++k) m.next_obs.push_back(float(r.observation(k)));
      m.true_reward = r.reward;
      m.model_reward = float(r.reward);
      m.time_limit = r.time_limit;
      m.done = r.done();
      f.transitions.push_back(m);
      if (!partial) store.add(obs.cast<float>(), action.cast<float>(), float(r.reward), r.done());
      obs = r.observation;
      if (r.done()) break;
    }
  }

  const surf::SegmentGeometry segment = surf::segment_geometry(f.config);
  f.pairs = store.sample_pairs(o.queries, segment.stored_steps(), rng);
  auto teacher_config = surf::teacher::teacher_preset("oracle");
  teacher_config.segment = segment;
  surf::teacher::ScriptedTeacher teacher(teacher_config);
  f.oracle = teacher.label(f.pairs.reward_first, f.pairs.reward_second, rng);
  for (int i = 0; i < f.pairs.size(); ++i) {
    auto q = to_query_msg(f.pairs, i, spec.obs_dim, true);
    q.query_id = 1000 + i;
    q.feedback_round = i / o.per_round;
    q.task = f.config.task;
    surf_msgs::set_segment_geometry(q, segment);
    if (i == 6) q.first.true_reward.clear(), q.second.true_reward.clear();
    f.queries.push_back(q);
    if (i >= f.pairs.size() - 2) continue;  // unanswered
    surf_msgs::PreferenceLabel l;
    l.query_id = q.query_id;
    l.feedback_round = q.feedback_round;
    l.choice = to_choice(i < 3 ? Preference::kSkip : i < 5 ? Preference::kEqual : f.oracle[i]);
    l.teacher_id = "oracle";
    f.labels.push_back(l);
    if (i == 5) f.labels.push_back(l);  // a resend
  }
  return f;
}

void write_bag(const std::string& path, const Fixture& f, const BagContents& c) {
  rosbag::Bag bag(path, rosbag::bagmode::Write);
  const ros::Time t0(100.0);
  if (c.config) {
    std_msgs::String s;
    s.data = f.config_text;
    bag.write(kConfigTopic, t0, s);
  }
  if (c.transitions)
    for (const auto& t : f.transitions)
      bag.write(kTransitionsTopic, t0 + ros::Duration(1e-3 * (t.step + 1)), t);
  const ros::Time later = t0 + ros::Duration(1e-3 * (f.transitions.size() + 10));
  if (c.queries) {
    std::map<uint32_t, surf_msgs::QueryRound> rounds;
    for (const auto& q : f.queries) {
      auto& r = rounds[q.feedback_round];
      r.feedback_round = q.feedback_round;
      r.first_round = q.feedback_round == 0;
      r.episode_length = 1000;
      r.queries.push_back(q);
    }
    for (const auto& [n, r] : rounds) bag.write(kQueriesTopic, later + ros::Duration(n), r);
  }
  if (c.labels)
    for (size_t i = 0; i < f.labels.size(); ++i)
      bag.write(kLabelsTopic, later + ros::Duration(f.labels[i].feedback_round + 0.5 + 1e-3 * i),
                f.labels[i]);
  bag.close();
}

std::string scratch_folder(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("surf_train_offline_test_" + std::to_string(::getpid())) / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

std::string file_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

int run(const std::string& command, std::string& output, const std::string& log) {
  const int status = std::system((command + " > " + log + " 2>&1").c_str());
  output = file_text(log);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace surf_reward::test
