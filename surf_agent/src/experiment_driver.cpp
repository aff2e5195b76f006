#include "experiment_driver.h"

#include <std_msgs/String.h>
#include <surf_msgs/EvaluationResult.h>
#include <surf_msgs/ExperimentStatus.h>
#include <surf_msgs/FeedbackRoundResult.h>

#include <cmath>
#include <stdexcept>
#include <vector>

namespace surf_agent {
namespace {

template <typename T>
T required_param(ros::NodeHandle& nh, const std::string& name) {
  T value;
  if (!nh.getParam(name, value))
    throw std::invalid_argument("parameter ~" + name + " is required (load config/experiment_driver.yaml)");
  return value;
}

// Launch arguments that override the yaml when non-empty: ~task, ~method, ~budget, ...
std::vector<std::string> argument_overrides(ros::NodeHandle& p) {
  const std::vector<std::pair<std::string, std::string>> keys = {
      {"task", "task"},           {"method", "method"},           {"seed", "seed"},
      {"steps", "steps"},         {"budget", "feedback.budget"},  {"per_round", "feedback.per_round"},
      {"precision", "precision"}, {"teacher_preset", "feedback.teacher"}};
  std::vector<std::string> overrides;
  for (const auto& [param, key] : keys) {
    std::string value;
    if (p.getParam(param, value) && !value.empty()) overrides.push_back(key + "=" + value);
    int number;
    if (p.getParam(param, number)) overrides.push_back(key + "=" + std::to_string(number));
  }
  for (const auto& extra : required_param<std::vector<std::string>>(p, "overrides")) overrides.push_back(extra);
  return overrides;
}

}  // namespace

ExperimentDriver::ExperimentDriver(ros::NodeHandle& nh, ros::NodeHandle& p) {
  const auto config_path = required_param<std::string>(p, "config");
  std::string teacher = "scripted";
  p.getParam("teacher", teacher);
  if (teacher != "scripted")
    throw std::invalid_argument("teacher '" + teacher +
                                "': only the scripted teacher exists in this version (human and external teachers "
                                "need the split ROS graph, not implemented yet)");
  const auto preset = required_param<std::string>(p, "preset");
  status_period_ = required_param<double>(p, "status_period");
  surf::ExperimentConfig config = surf::load_experiment_config(config_path, preset, argument_overrides(p));
  const auto results_dir = required_param<std::string>(p, "results_dir");
  if (!results_dir.empty()) config.results_dir = results_dir;
  experiment_ = std::make_unique<surf::Experiment>(config);

  surf::RunRecorderOptions options;
  const auto run_name = required_param<std::string>(p, "run_name");
  options.folder = run_name.empty() ? surf::default_run_folder(config) : config.results_dir + "/" + run_name;
  options.commit = required_param<std::string>(p, "commit");
  options.progress_every_s = 10.0;
  recorder_ = std::make_unique<surf::RunRecorder>(*experiment_, options);
  if (required_param<bool>(p, "record_bag"))
    bag_ = std::make_unique<rosbag::Bag>(options.folder + "/run.bag", rosbag::bagmode::Write);

  status_pub_ = nh.advertise<surf_msgs::ExperimentStatus>("/surf/status", 10);
  eval_pub_ = nh.advertise<surf_msgs::EvaluationResult>("/surf/evaluation", 100, /*latch=*/true);
  round_pub_ = nh.advertise<surf_msgs::FeedbackRoundResult>("/surf/feedback_round", 100, /*latch=*/true);
  config_pub_ = nh.advertise<std_msgs::String>("/surf/config", 1, /*latch=*/true);
  std_msgs::String text;
  text.data = "commit: " + options.commit + "\n" + config.to_yaml();
  publish(config_pub_, "/surf/config", text);
  ROS_INFO_STREAM("experiment_driver: preset " << preset << ", results in " << options.folder << "\n" << text.data);
}

ExperimentDriver::~ExperimentDriver() {
  if (bag_) bag_->close();
}

template <typename M>
void ExperimentDriver::publish(ros::Publisher& pub, const std::string& topic, const M& msg) {
  pub.publish(msg);
  if (bag_) bag_->write(topic, ros::Time::now(), msg);
}

int ExperimentDriver::run() {
  last_status_ = ros::WallTime::now();
  while (ros::ok() && !experiment_->finished()) {
    experiment_->step(this);
    ros::spinOnce();
  }
  if (!experiment_->finished()) {
    ROS_WARN("experiment_driver: interrupted at step %ld; saving a checkpoint", static_cast<long>(experiment_->step_count()));
    recorder_->checkpoint();
    publish_status(false);
    return 1;
  }
  experiment_->finish(this);
  recorder_->checkpoint();
  publish_status(true);
  ROS_INFO("experiment_driver: finished %ld steps in %s; results in %s",
           static_cast<long>(experiment_->step_count()), surf::format_duration(experiment_->wall_seconds()).c_str(),
           recorder_->folder().c_str());
  return 0;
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
  surf_msgs::FeedbackRoundResult msg;
  msg.header.stamp = ros::Time::now();
  msg.feedback_round = r.round;
  msg.step = step;
  msg.asked = r.asked;
  msg.labelled = r.labelled;
  msg.total_feedback = r.total_feedback;
  msg.labelled_feedback = r.labelled_feedback;
  msg.unlabelled_pairs = r.unlabelled_pairs;
  msg.teacher_agreement = r.teacher_agreement;
  msg.reward_steps = r.update.steps;
  msg.reward_epochs = r.update.epochs;
  msg.train_accuracy = r.update.accuracy;
  msg.labelled_loss = r.update.labelled_loss;
  msg.unlabelled_loss = r.update.unlabelled_loss;
  msg.confident_fraction = r.update.confident_fraction;
  msg.seconds = r.seconds;
  publish(round_pub_, "/surf/feedback_round", msg);
}

void ExperimentDriver::on_step(int64_t step, const surf::rl::SacUpdateStats* update) {
  recorder_->on_step(step, update);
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
