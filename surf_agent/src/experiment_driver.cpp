#include "experiment_driver.h"

#include <surf_msgs/node_support.h>
#include <std_msgs/String.h>
#include <surf_msgs/EvaluationResult.h>
#include <surf_msgs/ExperimentStatus.h>
#include <surf_msgs/FeedbackRoundResult.h>
#include <surf_msgs/PixelFrame.h>
#include <surf_msgs/Transition.h>

#include "surf/common/check.h"
#include "surf/loop/config_flags.h"
#include "surf/loop/memory_forecast.h"
#include "surf_reward/message_conversion.h"
#include "remote_pixel_task.h"
#include "surf_sim/frame_conversion.h"
#include "surf_sim/sim_state_conversion.h"

#include <topic_tools/shape_shifter.h>

#include <filesystem>
#include <functional>
#include <fstream>
#include <set>

#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <vector>

namespace surf_agent {
namespace {

template <typename T>
T required_param(const ros::NodeHandle& nh, const std::string& name) {
  return surf_msgs::required_param<T>(nh, name, "config/experiment_driver.yaml");
}

// Launch arguments that override the yaml when non-empty (~task, ~method, ~budget, ... : surf/loop/config_flags.h),
// then ~set ("key=value key=value"), then the ~overrides list.
std::vector<std::string> argument_overrides(ros::NodeHandle& p) {
  std::vector<std::string> overrides;
  for (const auto& flag : surf::config_flags()) {
    std::string value;
    if (p.getParam(flag.param, value) && !value.empty()) overrides.push_back(flag.key + "=" + value);
    int number;
    if (p.getParam(flag.param, number)) overrides.push_back(flag.key + "=" + std::to_string(number));
  }
  std::string set;
  if (p.getParam("set", set))
    for (const auto& extra : surf::split_overrides(set)) overrides.push_back(extra);
  for (const auto& extra : required_param<std::vector<std::string>>(p, "overrides")) overrides.push_back(extra);
  return overrides;
}

// The commit a run folder's config.yaml records (its first start), "unknown" if none.
std::string recorded_commit(const std::string& config_file) {
  std::ifstream in(config_file);
  for (std::string line; std::getline(in, line);)
    if (line.rfind("commit: ", 0) == 0) return line.substr(8);
  return "unknown";
}

bool has_checkpoint(const std::string& folder) {
  namespace fs = std::filesystem;
  return fs::exists(fs::path(folder) / "checkpoint" / "experiment.ckpt") ||
         fs::exists(fs::path(folder) / "checkpoint.old" / "experiment.ckpt");
}

// ~resume: "" (a new run), a run folder, or "auto" (the folder of ~results_dir/~run_name if it holds a
// checkpoint, else a new run: for an agent the launch respawns). Returns the absolute folder or "".
std::string resume_folder(const std::string& resume, const std::string& results_dir, const std::string& run_name) {
  if (resume.empty()) return "";
  std::string folder = resume;
  if (resume == "auto") {
    if (run_name.empty() || results_dir.empty())
      throw std::invalid_argument("~resume auto needs ~results_dir and ~run_name (the run folder to continue)");
    folder = results_dir + "/" + run_name;
    if (!has_checkpoint(folder)) return "";
  }
  folder = std::filesystem::absolute(folder).lexically_normal().string();
  if (!std::filesystem::exists(folder + "/config.yaml"))
    throw std::invalid_argument("cannot resume " + folder + ": no config.yaml (not a run folder)");
  if (!has_checkpoint(folder))
    throw std::invalid_argument("cannot resume " + folder + ": it has no checkpoint (the run never saved one)");
  return folder;
}

// A new run's folder that the driver's constructor creates is removed again when the constructor fails after it (a
// setting refused late, no simulator): a refused start leaves nothing behind. `close` first lets go of what the
// driver holds open in it (the bag, the lock).
class NewFolderGuard {
 public:
  NewFolderGuard(const std::string& folder, bool made_here, std::function<void()> close)
      : folder_(folder), armed_(made_here), close_(std::move(close)) {}
  ~NewFolderGuard() {
    if (!armed_) return;
    close_();
    std::error_code ignored;
    std::filesystem::remove_all(folder_, ignored);
  }
  void keep() { armed_ = false; }

 private:
  std::string folder_;
  bool armed_;
  std::function<void()> close_;
};

}  // namespace

ExperimentDriver::ExperimentDriver(ros::NodeHandle& nh, ros::NodeHandle& p) {
  surf_msgs::log_effective_params(p, "agent");
  const auto config_path = required_param<std::string>(p, "config");
  const bool graph = required_param<bool>(p, "graph");
  const auto teacher = required_param<std::string>(p, "teacher");
  if (!graph && teacher != "scripted")
    throw std::invalid_argument("teacher '" + teacher + "' needs the split graph (agent_node, reward_node and a "
                                "teacher node: launch/experiment.launch graph:=true); the in-process driver has "
                                "only the scripted teacher");
  const auto preset = required_param<std::string>(p, "preset");
  status_period_ = required_param<double>(p, "status_period");
  const auto results_dir = required_param<std::string>(p, "results_dir");
  const auto run_name = required_param<std::string>(p, "run_name");
  surf::RunRecorderOptions options;
  options.progress_every_s = 10.0;
  const std::string resume = resume_folder(required_param<std::string>(p, "resume"), results_dir, run_name);
  surf::ExperimentConfig config;
  if (!resume.empty()) {
    // The run of <folder>/config.yaml continues from its checkpoint; the other launch arguments are not used.
    config = surf::load_resolved_config(resume + "/config.yaml");
    options.folder = resume;
    options.commit = recorded_commit(resume + "/config.yaml");
    options.resume = true;
    resuming_ = true;
  } else {
    config = surf::load_experiment_config(config_path, preset, argument_overrides(p));
    if (!results_dir.empty()) config.results_dir = results_dir;
    options.folder = run_name.empty() ? surf::default_run_folder(config) : config.results_dir + "/" + run_name;
    options.folder = std::filesystem::absolute(options.folder).lexically_normal().string();
    options.commit = required_param<std::string>(p, "commit");
  }
  checkpoint_after_round_ = graph && required_param<bool>(p, "checkpoint_after_round");
  record_frames_ = required_param<bool>(p, "record_frames");
  // Before /surf/config goes out, so that no teacher starts on a run that cannot run here. A pixel run learns its
  // reward inside this node (the pixel reward model trains on the frame replay held here); the perfect teacher
  // answers in process (teacher scripted), a human or outside teacher through PixelLabelExchange. A session
  // holds the agent until its labels are in, so there is no asynchronous pixel feedback.
  const bool pixel_preferences = graph && config.pixels_run() && config.method != "sac";
  bool pixel_true_rewards = false;
  if (pixel_preferences && teacher != "scripted") {
    if (teacher != "human" && teacher != "external")
      throw std::invalid_argument("~teacher must be scripted, human or external, got '" + teacher + "'");
    const auto feedback = required_param<std::string>(p, "feedback");
    if (feedback != "sync")
      throw std::invalid_argument(surf::str(
          "observation = pixels with method '", config.method, "' and feedback '", feedback, "': a pixel session "
          "holds the agent until its labels are in (the reward model trains in agent_node on the frame replay), so "
          "pixel runs take feedback sync only (docs/pixels.md)"));
    pixel_true_rewards = required_param<bool>(p, "pixel_send_true_rewards");
    if (pixel_true_rewards && teacher == "human")
      throw std::invalid_argument("~pixel_send_true_rewards with teacher 'human': a human teacher never gets the "
                                  "true rewards");
  }
  status_pub_ = nh.advertise<surf_msgs::ExperimentStatus>("/surf/status", 10);
  eval_pub_ = nh.advertise<surf_msgs::EvaluationResult>("/surf/evaluation", 100, /*latch=*/true);
  round_pub_ = nh.advertise<surf_msgs::FeedbackRoundResult>("/surf/feedback_round", 100, /*latch=*/true);
  config_pub_ = nh.advertise<std_msgs::String>("/surf/config", 1, /*latch=*/true);
  transition_pub_ = nh.advertise<surf_msgs::Transition>("/surf/transitions", 2000);
  if (config.pixels_run()) frame_pub_ = nh.advertise<surf_msgs::PixelFrame>("/surf/frames", 100);
  const bool record = required_param<bool>(p, "record_bag");
  const bool new_folder_made = !resuming_ && !std::filesystem::exists(options.folder);
  std::filesystem::create_directories(options.folder);
  // Another agent on the same folder (the same resume launched twice) stops here, before a bag or a checkpoint
  // read: FolderInUse names the folder.
  folder_lock_ = std::make_unique<surf::FolderLock>(options.folder);
  // Only once the lock is ours: a second start into the same new folder must not remove the first one's.
  NewFolderGuard new_folder(options.folder, new_folder_made, [this] {
    record_subs_.clear();
    bag_.reset();
    recorder_.reset();
    folder_lock_.reset();
  });
  if (record) {
    // One writer, in this thread: this node's messages are written as they are published (nothing can be
    // dropped), the other nodes' topics through subscriptions with deep queues (their rates are low; the
    // recorder-as-a-process lost transitions under load because rosbag record's queues overflowed).
    // A resumed run records into run.resumed-<k>.bag: the first bag may be unindexed (its writer was killed;
    // `rosbag reindex` repairs it) and is never rewritten.
    std::string bag_path = options.folder + "/run.bag";
    for (int k = 1; resuming_ && std::filesystem::exists(bag_path); ++k)
      bag_path = options.folder + "/run.resumed-" + std::to_string(k) + ".bag";
    bag_ = std::make_unique<rosbag::Bag>(bag_path, rosbag::bagmode::Write);
    const std::set<std::string> own = {"/surf/config", "/surf/status", "/surf/evaluation", "/surf/feedback_round",
                                       "/surf/transitions", "/surf/frames"};
    if (graph) {
      for (const auto& topic : required_param<std::vector<std::string>>(p, "record_topics")) {
        if (own.count(topic)) continue;
        // With the publisher's connection header (type, latching, callerid), as rosbag record stores it.
        boost::function<void(const ros::MessageEvent<topic_tools::ShapeShifter const>&)> write =
            [this, topic](const ros::MessageEvent<topic_tools::ShapeShifter const>& event) {
              if (bag_) bag_->write(topic, event);
            };
        record_subs_.push_back(
            nh.subscribe<topic_tools::ShapeShifter, const ros::MessageEvent<topic_tools::ShapeShifter const>&>(
                topic, 100000, write));
      }
    }
  }
  // The resolved configuration first: the reward node builds its learner from it.
  std_msgs::String text;
  text.data = "commit: " + options.commit + "\nrun_folder: " + options.folder + "\n" + config.to_yaml();
  publish(config_pub_, "/surf/config", text);
  ROS_INFO_STREAM("agent: preset " << config.preset << (graph ? ", split graph" : ", in process") << ", results in "
                                   << options.folder << "\n" << text.data);

  surf::ExperimentParts parts;
  if (graph) {
    const auto sim = required_param<std::string>(p, "sim_namespace");
    const double timeout = required_param<double>(p, "connect_timeout");
    auto task = std::make_unique<RemoteTask>(nh, sim, timeout);
    train_task_ = task.get();
    if (config.pixels_run()) {  // sim_node renders; evaluation runs on the same environment between episodes
      parts.pixel_env = std::make_unique<RemotePixelTask>(std::move(task), surf::pixel_options(config), sim, timeout);
    } else {
      parts.task = std::move(task);
      auto eval_task = std::make_unique<RemoteTask>(nh, sim, timeout);
      eval_task_ = eval_task.get();
      parts.eval_task = std::move(eval_task);
    }
    if (config.method != "sac" && !config.pixels_run()) {
      RemoteLearnerOptions o;
      o.transitions_service = required_param<std::string>(p, "transitions_service");
      o.feedback_service = required_param<std::string>(p, "feedback_service");
      o.model_topic = required_param<std::string>(p, "model_topic");
      o.coverage_topic = required_param<std::string>(p, "coverage_topic");
      o.timeout = timeout;
      const int batch = required_param<int>(p, "transition_batch");
      if (batch < 1) throw std::invalid_argument(surf::str("~transition_batch must be >= 1, got ", batch));
      o.batch_steps = static_cast<size_t>(batch);
      const auto feedback = required_param<std::string>(p, "feedback");
      if (feedback != "sync" && feedback != "async")
        throw std::invalid_argument("~feedback must be sync or async, got '" + feedback + "'");
      o.asynchronous = feedback == "async";
      open_rounds_timeout_ = required_param<double>(p, "open_rounds_timeout");
      o.status_topic = required_param<std::string>(p, "learner_status_topic");
      o.progress_topic = required_param<std::string>(p, "learner_progress_topic");
      o.resuming = resuming_;
      auto learner = std::make_unique<RemoteLearner>(nh, config, train_task_->spec(), o);
      remote_learner_ = learner.get();
      parts.learner = std::move(learner);
    }
  }
  experiment_ = std::make_unique<surf::Experiment>(config, std::move(parts));
  if (resuming_) {
    // The learner first (it checks that reward_node holds the checkpoint's steps), then the simulator's state.
    experiment_->load_checkpoint(options.folder + "/checkpoint");
    ROS_INFO("agent: resuming %s at step %ld of %ld from %s/checkpoint", config.method.c_str(),
             static_cast<long>(experiment_->step_count()), static_cast<long>(config.steps), options.folder.c_str());
  }
  if (experiment_->pixels()) {  // the frame replay grows for days (surf/loop/memory_forecast.h)
    const std::string warning = surf::replay_memory_warning(surf::forecast_frame_replay(*experiment_),
                                                            surf::available_memory_bytes());
    if (!warning.empty()) ROS_WARN("agent: %s", warning.c_str());
  }
  if (pixel_preferences && teacher != "scripted") {
    PixelLabelExchangeOptions o;
    o.queries_topic = required_param<std::string>(p, "queries_topic");
    o.labels_topic = required_param<std::string>(p, "labels_topic");
    o.submit_service = required_param<std::string>(p, "submit_service");
    o.status_topic = required_param<std::string>(p, "learner_status_topic");
    o.progress_topic = required_param<std::string>(p, "learner_progress_topic");
    o.send_true_rewards = pixel_true_rewards;
    o.status_period = status_period_;
    pixel_exchange_ = std::make_unique<PixelLabelExchange>(nh, *experiment_, o);
    experiment_->set_checkpoint_extra(
        [this](const std::string& checkpoint) { pixel_exchange_->save_states(checkpoint); });
    if (resuming_) pixel_exchange_->load_states(surf::Experiment::checkpoint_location(options.folder + "/checkpoint"));
    experiment_->set_pixel_labeller(
        [this](const surf::PixelLabelRequest& request) { return pixel_exchange_->label(request); });
    ROS_INFO("agent: pixel sessions are answered by the %s teacher on %s / %s (the reward model trains here)",
             teacher.c_str(), o.queries_topic.c_str(), o.submit_service.c_str());
  }
  recorder_ = std::make_unique<surf::RunRecorder>(*experiment_, options);
  new_folder.keep();
}

ExperimentDriver::~ExperimentDriver() {
  if (!bag_) return;
  ros::spinOnce();  // what the other nodes sent last
  record_subs_.clear();
  bag_->close();
}

template <typename M>
void ExperimentDriver::publish(ros::Publisher& pub, const std::string& topic, const M& msg, bool record) {
  pub.publish(msg);
  if (!bag_ || !record) return;
  // The connection header a subscriber would see, so that `rosbag play` latches the latched topics again
  // (a bag written without one plays everything unlatched).
  auto& header = bag_headers_[topic];
  if (!header) {
    header = boost::make_shared<ros::M_string>();
    (*header)["type"] = ros::message_traits::datatype(msg);
    (*header)["md5sum"] = ros::message_traits::md5sum(msg);
    (*header)["message_definition"] = ros::message_traits::definition(msg);
    (*header)["callerid"] = ros::this_node::getName();
    (*header)["latching"] = pub.isLatched() ? "1" : "0";
  }
  bag_->write(topic, ros::Time::now(), msg, header);
}

// <folder>/learning_curve.png by the project's plotting script (return, success rate where the task has one,
// feedback rounds marked); a failure is reported and does not fail the run.
static void plot_learning_curve(const std::string& folder) {
  const std::string command = std::string("/usr/bin/python3 '") + SURF_PLOT_SCRIPT + "' '" + folder + "' > /dev/null";
  if (std::system(command.c_str()) != 0) ROS_WARN("agent: plotting %s/learning_curve.png failed", folder.c_str());
}

int ExperimentDriver::run() {
  last_status_ = ros::WallTime::now();
  if (resuming_ && experiment_->finished()) {
    ROS_INFO("agent: %s has finished already (its checkpoint is at the last step); nothing to do",
             recorder_->folder().c_str());
    publish_status(true);
    ros::WallDuration(1.0).sleep();
    return 0;
  }
  while (ros::ok() && !experiment_->finished()) {
    experiment_->step(this);
    ros::spinOnce();
  }
  if (!experiment_->finished()) {
    surf_msgs::warn_even_at_shutdown(surf::str("agent: interrupted at step ", experiment_->step_count(),
                                               "; saving a checkpoint"));
    try {
      recorder_->checkpoint();
    } catch (const std::exception& e) {  // e.g. reward_node already gone: its steps could not be sent
      surf_msgs::warn_even_at_shutdown(surf::str("agent: no checkpoint at the interruption (", e.what(),
                                                 "); a resume starts from the last one"));
    }
    publish_status(false);
    return 1;
  }
  if (remote_learner_ && !remote_learner_->wait_for_open_rounds(open_rounds_timeout_))
    ROS_WARN("agent: asynchronous feedback still open after %.0f s; finishing without it", open_rounds_timeout_);
  experiment_->finish(this);
  recorder_->checkpoint();
  plot_learning_curve(recorder_->folder());
  publish_status(true);
  ros::WallDuration(1.0).sleep();  // ROS 1 drops what is queued when a node exits: let the last status go out
  if (train_task_ && !eval_task_)  // a pixel run: one environment, one call per agent step
    ROS_INFO("agent: waited for the simulator %.3f ms per agent step (%ld calls, training and evaluation)",
             train_task_->mean_wait_ms(), static_cast<long>(train_task_->steps_called()));
  else if (train_task_)  // what the split graph costs per step (training steps overlap the SAC update)
    ROS_INFO("agent: waited for the simulator %.3f ms per training step (%ld), %.3f ms per evaluation step (%ld)",
             train_task_->mean_wait_ms(), static_cast<long>(train_task_->steps_called()), eval_task_->mean_wait_ms(),
             static_cast<long>(eval_task_->steps_called()));
  ROS_INFO("agent: finished %ld steps in %s; results in %s",
           static_cast<long>(experiment_->step_count()), surf::format_duration(experiment_->wall_seconds()).c_str(),
           recorder_->folder().c_str());
  recorder_->write_summary();  // the last lines of the run (scripts/experiment prints them again after roslaunch)
  return 0;
}

void ExperimentDriver::on_learner_progress(const surf::LearnerProgress& p) {
  recorder_->on_learner_progress(p);
  if (pixel_exchange_) pixel_exchange_->on_learner_progress(p);
}

void ExperimentDriver::on_episode(const surf::EpisodeSummary& e) { recorder_->on_episode(e); }

void ExperimentDriver::on_evaluation(const surf::EvaluationSummary& e) {
  recorder_->on_evaluation(e);
  last_eval_mean_ = e.mean_return;
  have_eval_ = true;
  surf_msgs::EvaluationResult msg;
  msg.header.stamp = ros::Time::now();
  msg.step = e.step;
  msg.returns = e.returns;
  msg.mean_return = e.mean_return;
  msg.std_return = e.std_return;
  msg.success_rate = e.success_rate;
  msg.total_feedback = e.total_feedback;
  msg.labelled_feedback = e.labelled_feedback;
  msg.wall_time = e.wall_seconds;
  publish(eval_pub_, "/surf/evaluation", msg);
}

void ExperimentDriver::on_feedback_round(int64_t step, const surf::FeedbackRoundStats& r) {
  recorder_->on_feedback_round(step, r);
  round_ended_ = true;
  surf_msgs::FeedbackRoundResult msg = surf_reward::to_result_msg(r, static_cast<uint64_t>(step));
  msg.header.stamp = ros::Time::now();
  publish(round_pub_, "/surf/feedback_round", msg);
}

void ExperimentDriver::on_transition(const surf::TransitionRecord& t) {
  surf_msgs::Transition m;
  m.header.stamp = ros::Time::now();
  m.episode = static_cast<uint32_t>(t.episode);
  m.episode_step = static_cast<uint32_t>(t.episode_step);
  m.step = static_cast<uint64_t>(t.step);
  m.obs.assign(t.obs->data(), t.obs->data() + t.obs->size());
  m.action.assign(t.action->data(), t.action->data() + t.action->size());
  m.next_obs.assign(t.next_obs->data(), t.next_obs->data() + t.next_obs->size());
  m.true_reward = t.true_reward;
  m.model_reward = t.model_reward;
  m.success = t.success;
  m.time_limit = t.time_limit;
  m.done = t.done;
  // The state the action was taken in: from sim_node's answer in the graph, from the in-process task here
  // (so that a human teacher can be shown segments of either kind of run, e.g. by replaying its bag).
  if (train_task_) {
    m.state = train_task_->state_before_last_step();
  } else if (t.state_before) {
    m.state = surf_sim::to_msg(*t.state_before);
  }
  publish(transition_pub_, "/surf/transitions", m);
  if (remote_learner_) remote_learner_->queue(m);
  if (pixel_exchange_)  // the GUI renders a pixel query's clips from these states
    pixel_exchange_->record_step(static_cast<uint64_t>(t.episode), t.episode_step, t.obs->data(),
                                 static_cast<int>(t.obs->size()), m.state);
  if (const surf::PixelEnv* env = experiment_->pixel_env()) publish_frames(t, *env);
}

void ExperimentDriver::publish_frames(const surf::TransitionRecord& t, const surf::PixelEnv& env) {
  const bool record = bag_ && record_frames_;
  if (!record && frame_pub_.getNumSubscribers() == 0) return;  // the conversion costs a copy per step
  surf_msgs::PixelFrame f;
  f.episode = static_cast<uint32_t>(t.episode);
  const auto send = [&](const std::vector<std::uint8_t>& chw, uint64_t step, int agent_step) {
    f.step = step;
    f.agent_step = static_cast<uint32_t>(agent_step);
    f.image = surf_sim::chw_to_image_msg(chw, env.size(), env.camera());
    f.image.header.stamp = ros::Time::now();
    f.image.header.seq = static_cast<uint32_t>(step);
    publish(frame_pub_, "/surf/frames", f, record);
  };
  // (first_frame() is empty only right after a restore, which never falls on an episode's first step)
  if (t.episode_step == 0 && !env.first_frame().empty()) send(env.first_frame(), static_cast<uint64_t>(t.step), 0);
  send(env.frame(), static_cast<uint64_t>(t.step) + 1, t.episode_step + 1);
}

void ExperimentDriver::on_step_end(int64_t steps_done) {
  recorder_->on_step_end(steps_done);
  // In the graph, a checkpoint right after each round: a resumed agent then never finds reward_node more than
  // one round ahead, and that round it asks again and is answered from the learner's last result.
  if (round_ended_ && checkpoint_after_round_ && !experiment_->finished()) recorder_->checkpoint();
  round_ended_ = false;
}

void ExperimentDriver::on_step(int64_t step, const surf::rl::SacUpdateStats* update) {
  recorder_->on_step(step, update);
  if (pixel_exchange_) pixel_exchange_->publish_status_if_due();
  if ((ros::WallTime::now() - last_status_).toSec() >= status_period_) {
    last_status_ = ros::WallTime::now();
    publish_status(false);
  }
}

void ExperimentDriver::publish_status(bool finished) {
  const auto& c = experiment_->config();
  surf_msgs::ExperimentStatus s;
  s.header.stamp = ros::Time::now();
  s.task = c.task;
  s.method = c.method;
  s.seed = c.seed;
  s.step = experiment_->step_count();
  s.total_steps = c.steps;
  s.phase = surf::to_string(experiment_->phase());
  s.elapsed = experiment_->wall_seconds();
  s.steps_per_second = s.elapsed > 0 ? s.step / s.elapsed : 0.0;
  s.eta = s.steps_per_second > 0 ? (s.total_steps - s.step) / s.steps_per_second : -1.0;
  s.total_feedback = experiment_->total_feedback();
  s.labelled_feedback = experiment_->labelled_feedback();
  s.budget = c.method == "sac" ? 0 : c.feedback.budget;
  s.last_eval_mean_return = have_eval_ ? last_eval_mean_ : NAN;
  s.finished = finished;
  publish(status_pub_, "/surf/status", s);
}

}  // namespace surf_agent
