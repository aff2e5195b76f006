#include "reward_learner_bridge.h"
#include "replay_overrides.h"
#include "reward_node_params.h"

#include <surf_msgs/node_support.h>
#include <ros/topic.h>
#include <surf_msgs/QueryRound.h>
#include <surf_msgs/RewardLearnerStatus.h>
#include <surf_msgs/RewardModel.h>
#include <surf_msgs/segment_geometry.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "surf/common/check.h"
#include "surf/tasks/task.h"
#include "surf_reward/message_conversion.h"

namespace surf_reward {

RewardLearnerBridge::RewardLearnerBridge(ros::NodeHandle& nh, ros::NodeHandle& p) : nh_(nh) {
  surf_msgs::log_effective_params(p, "reward_node");
  const auto config_topic = reward_node_param<std::string>(p, "config_topic");
  const double timeout = reward_node_param<double>(p, "config_timeout");
  send_true_rewards_ = reward_node_param<bool>(p, "send_true_rewards");
  send_states_ = reward_node_param<bool>(p, "send_states");
  const double status_period = reward_node_param<double>(p, "status_period");
  const auto journal = reward_node_param<std::string>(p, "journal");

  ROS_INFO("reward_node: waiting for the run's configuration on %s", config_topic.c_str());
  const std::string config_text = surf_msgs::wait_for_run_config(nh, config_topic, timeout, "reward_node");
  const YAML::Node meta = YAML::Load(config_text);
  commit_ = meta["commit"] ? meta["commit"].as<std::string>() : "unknown";
  run_folder_ = meta["run_folder"] ? meta["run_folder"].as<std::string>() : "";
  const auto own_folder = reward_node_param<std::string>(p, "run_folder");
  if (!own_folder.empty())  // e.g. a replay of a recorded run: its folder stays untouched
    run_folder_ = std::filesystem::absolute(own_folder).lexically_normal().string();
  config_ = surf::parse_resolved_config_text(config_text, config_topic);
  const auto overrides = reward_node_param<std::vector<std::string>>(p, "config_overrides");
  check_config_overrides(overrides, !reward_node_param<std::string>(p, "replay_transitions_topic").empty());
  if (!overrides.empty()) {
    config_ = surf::with_overrides(config_, overrides);
    std::string list;
    for (const auto& o : overrides) list += " " + o;
    ROS_INFO("reward_node: replaying with the recorded configuration changed by:%s", list.c_str());
  }
  if (config_.learner_method() != "pebble" && config_.learner_method() != "surf") {  // sac
    ROS_INFO("reward_node: method %s learns no reward; nothing to do", config_.method.c_str());
    return;
  }
  if (config_.pixels_run()) {  // the pixel reward model trains on the frame replay inside agent_node
    ROS_INFO("reward_node: a pixel run learns its reward inside agent_node (docs/pixels.md); nothing to do");
    return;
  }
  active_ = true;
  const auto task = surf::make_task(config_.task);
  obs_dim_ = task->spec().obs_dim;
  action_dim_ = task->spec().action_dim;
  episode_length_ = task->spec().episode_length;
  learner_ = std::make_unique<surf::PreferenceLearner>(config_, obs_dim_, action_dim_, episode_length_,
                                                       surf::learner_stream_seed(config_.seed));
  session_ = std::make_unique<surf::LearnerSession>(*learner_, config_.feedback.budget);
  const auto initial = reward_node_param<std::string>(p, "initial_model");
  if (!initial.empty()) {  // e.g. a train_offline folder: version 0 is that model instead of a random one
    const surf::ExperimentConfig trained = surf::load_resolved_config(initial + "/config.yaml");
    if (trained.task != config_.task)
      throw std::invalid_argument("initial model " + initial + " was trained on " + trained.task + ", the run is " +
                                  config_.task);
    learner_->ensemble().load(initial + "/checkpoint/reward.ckpt");
    ROS_INFO("reward_node: initial reward model from %s", initial.c_str());
  }
  queries_pub_ = nh.advertise<surf_msgs::QueryRound>(reward_node_param<std::string>(p, "queries_topic"), 1, true);
  labels_pub_ = nh.advertise<surf_msgs::PreferenceLabel>(reward_node_param<std::string>(p, "labels_topic"), 1000);
  model_pub_ = nh.advertise<surf_msgs::RewardModel>(reward_node_param<std::string>(p, "model_topic"), 1, true);
  if (config_.ppe.morse)
    coverage_pub_ = CoverageModelPublisher(nh, reward_node_param<std::string>(p, "coverage_topic"));
  status_pub_ = nh.advertise<surf_msgs::RewardLearnerStatus>(reward_node_param<std::string>(p, "status_topic"), 10);
  progress_ = LearnerProgressPublisher(nh, reward_node_param<std::string>(p, "progress_topic"),
                                       reward_node_param<double>(p, "progress_period"),
                                       static_cast<int>(surf::FeedbackSchedule(config_).rounds().size()));
  fault_after_ = reward_node_param<int>(p, "fault_exit_after_labels");
  fault_marker_ = reward_node_param<std::string>(p, "fault_marker");
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const std::string path =
        journal.empty() ? "" : journal.front() == '/' || run_folder_.empty() ? journal : run_folder_ + "/" + journal;
    if (!path.empty()) {
      if (!run_folder_.empty()) std::filesystem::create_directories(run_folder_);
      if (send_states_) state_log_ = std::make_unique<EpisodeStateLog>(path + ".states");
      replay(path, config_text);
      if (replayed_ && state_log_) restore_states_from_log();
      journal_ = std::make_unique<LearnerJournal>(path);
      if (!replayed_) journal_->append_run(config_text);
    }
    publish_model();
    if (learner_->round_open()) queries_pub_.publish(open_round_msg_);  // teachers see the open round again
    if (replayed_) {
      // The labels stored just before a crash may not have reached the bag: publish the latest round's again
      // (a bag reader drops identical resends).
      const int latest = learner_->round_open() ? learner_->rounds() : learner_->rounds() - 1;
      for (const auto& [id, label] : label_msgs_)
        if (int(session_->issued(id)->round) == latest) labels_pub_.publish(label);
    }
  }
  transitions_srv_ = nh.advertiseService(reward_node_param<std::string>(p, "transitions_service"),
                                         &RewardLearnerBridge::add_transitions, this);
  feedback_srv_ = nh.advertiseService(reward_node_param<std::string>(p, "feedback_service"),
                                      &RewardLearnerBridge::feedback_round, this);
  submit_srv_ = nh.advertiseService(reward_node_param<std::string>(p, "submit_service"),
                                    &RewardLearnerBridge::submit_labels, this);
  status_timer_ = nh.createWallTimer(ros::WallDuration(status_period), [this](const ros::WallTimerEvent&) {
    std::lock_guard<std::mutex> lock(mutex_);
    publish_status();
  });
  ROS_INFO_STREAM("reward_node: " << config_.task << " " << config_.method << " seed " << config_.seed << ", budget "
                                  << config_.feedback.budget << ", true rewards in queries: " << send_true_rewards_
                                  << ", states: " << send_states_ << ", run folder '" << run_folder_ << "'");
}

RewardLearnerBridge::~RewardLearnerBridge() { round_done_.notify_all(); }

void RewardLearnerBridge::attach_states(surf_msgs::SegmentPairQuery& q) const {
  for (auto* s : {&q.first, &q.second}) {
    const auto& states = episode_states_.at(size_t(int64_t(s->episode) - states_evicted_));
    s->states.assign(states.begin() + s->start_step, states.begin() + s->start_step + s->steps);
  }
}

void RewardLearnerBridge::refuse(const std::string& reason, Refused what) {
  session_->refuse(reason, what);
  ROS_WARN("reward_node: refused: %s", reason.c_str());
  publish_status();
}

bool RewardLearnerBridge::add_transitions(surf_msgs::AddTransitions::Request& req,
                                          surf_msgs::AddTransitions::Response& res) {
  std::lock_guard<std::mutex> lock(mutex_);
  const std::string error = store_transitions(req, true);
  if (!error.empty()) refuse(error, Refused::kTransitions);
  res.ok = error.empty();
  res.error = error;
  res.next_step = session_->next_step();
  return true;
}

std::string RewardLearnerBridge::store_transitions(const surf_msgs::AddTransitions::Request& req, bool live) {
  // Every transition must be well-formed; those already stored (a resend) are skipped, the rest must follow
  // on without a gap (the session's rule).
  size_t first = 0;
  try {
    std::vector<uint64_t> steps;
    for (const auto& t : req.transitions) {
      validate_transition(t, obs_dim_, action_dim_);
      steps.push_back(t.step);
    }
    if (std::string error = session_->check_steps(steps, &first); !error.empty()) return error;
  } catch (const std::exception& e) {
    return e.what();
  }
  if (first == req.transitions.size()) return "";
  if (live && journal_) {  // on disk before the answer
    if (state_log_) {
      // The states go to the episodes' files first, then the journal gets the transitions without them (the
      // journal is the commit point: states of transitions it never got are cut off on restart).
      std::vector<const surf_msgs::SimState*> batch;
      uint64_t episode = current_episode_;
      for (size_t i = first; i < req.transitions.size(); ++i) {
        batch.push_back(&req.transitions[i].state);
        if (req.transitions[i].done || i + 1 == req.transitions.size()) {
          state_log_->append(episode++, batch);
          batch.clear();
        }
      }
      surf_msgs::AddTransitions::Request stripped = req;
      for (auto& t : stripped.transitions) t.state = surf_msgs::SimState();
      journal_->append(stripped);
    } else {
      journal_->append(req);
    }
  }
  for (size_t i = first; i < req.transitions.size(); ++i) {
    const auto& t = req.transitions[i];
    session_->store_step(t.obs.data(), t.action.data(), static_cast<float>(t.true_reward), t.done);
    current_states_.push_back(send_states_ ? t.state : surf_msgs::SimState());
    if (t.done) {
      episode_states_.push_back(std::move(current_states_));
      current_states_.clear();
      ++current_episode_;
      while (int(episode_states_.size()) > learner_->episodes().max_episodes()) {
        episode_states_.pop_front();
        if (live && state_log_) state_log_->remove(uint64_t(states_evicted_));
        ++states_evicted_;
      }
    }
  }
  return "";
}

bool RewardLearnerBridge::feedback_round(surf_msgs::RunFeedbackRound::Request& req,
                                         surf_msgs::RunFeedbackRound::Response& res) {
  std::unique_lock<std::mutex> lock(mutex_);
  auto fail = [&](const std::string& why) {
    res.ok = false;
    res.error = why;
    refuse(surf::str("feedback round at step ", req.step, ": ", why), Refused::kRound);
    return true;
  };
  std::string why;
  switch (session_->decide(to_round_request(req), &why)) {
    case surf::RoundDecision::kAnswerLast:  // a resend of a completed round
      res = last_result_;
      return true;
    case surf::RoundDecision::kAcknowledge:  // a resend of an asynchronous request: already queued, open or done
      res.ok = true;
      res.result.asked = req.max_queries;
      return true;
    case surf::RoundDecision::kRefuse:
      return fail(why);
    case surf::RoundDecision::kOpen: {
      if (const std::string malformed = round_request_error(req); !malformed.empty()) return fail(malformed);
      if (journal_) journal_->append(req);  // on disk before anything happens
      const std::string error = request_round(req, true);
      if (!error.empty()) return fail(error);
      if (!req.wait) {
        res.ok = true;
        res.result.asked = req.max_queries;
        return true;
      }
      break;
    }
    case surf::RoundDecision::kWait:  // the open round this request asked for before
      break;
  }
  const int round = learner_->rounds();
  while (ros::ok() && learner_->rounds() <= round) round_done_.wait_for(lock, std::chrono::seconds(1));
  if (learner_->rounds() <= round) return fail("shutting down");
  res = last_result_;
  return true;
}

std::string RewardLearnerBridge::request_round(const surf_msgs::RunFeedbackRound::Request& req, bool live) {
  bool opened = false;
  const std::string error = session_->request_round(to_round_request(req), &opened);
  if (!error.empty()) return error;
  if (opened) {
    build_open_round(live);
  } else if (live) {
    ROS_INFO("reward_node: round request at step %lu queued behind the open round",
             static_cast<unsigned long>(req.step));
  }
  return "";
}

void RewardLearnerBridge::build_open_round(bool live) {
  const surf::reward::SegmentPairs& pairs = learner_->open_queries();
  surf_msgs::QueryRound round;
  round.header.stamp = ros::Time::now();
  round.feedback_round = learner_->rounds();
  round.first_round = learner_->rounds() == 0;
  round.recent_true_returns = session_->open_request().recent_true_returns;
  round.episode_length = episode_length_;
  round.budget_left = config_.feedback.budget - learner_->total_feedback() - pairs.size();
  for (int i = 0; i < pairs.size(); ++i) {
    surf_msgs::SegmentPairQuery q = to_query_msg(pairs, i, obs_dim_, send_true_rewards_);
    q.header.stamp = round.header.stamp;
    q.query_id = session_->open_ids().at(size_t(i));
    q.feedback_round = round.feedback_round;
    q.task = config_.task;
    surf_msgs::set_segment_geometry(q, learner_->segment());
    if (send_states_) attach_states(q);
    round.queries.push_back(std::move(q));
  }
  open_round_msg_ = round;
  if (live) {
    queries_pub_.publish(round);
    ROS_INFO("reward_node: round %u at step %lu: %zu queries out", round.feedback_round,
             static_cast<unsigned long>(session_->open_step()), round.queries.size());
    publish_status();
    teacher_stage_start_ = ros::WallTime::now();
    progress_.publish(teacher_progress(), true);
  }
}

std::string RewardLearnerBridge::check_label(const surf_msgs::PreferenceLabel& label) const {
  if (!session_->issued(label.query_id)) return surf::str("unknown query id ", label.query_id);
  if (const std::string malformed = label_field_error(label); !malformed.empty()) return malformed;
  return session_->check_label(label.query_id, label.feedback_round, from_choice(label.choice));
}

void RewardLearnerBridge::accept_label(const surf_msgs::PreferenceLabel& label, bool live) {
  const auto choice = from_choice(label.choice);
  if (session_->stored(label.query_id)) {  // a resend of a stored label
    session_->accept_label(label.query_id, choice);
    return;
  }
  if (live && journal_) journal_->append(label);  // on disk before the answer (and before it counts as stored)
  session_->accept_label(label.query_id, choice);
  label_msgs_[label.query_id] = label;
  if (live) {
    labels_pub_.publish(label);
    // Fault injection for the restart test: die after storing, before answering (once per marker file).
    if (fault_after_ > 0 && ++fault_count_ >= fault_after_ && !std::filesystem::exists(fault_marker_)) {
      std::ofstream(fault_marker_) << "reward_node crashed on purpose after " << fault_after_ << " labels\n";
      ROS_ERROR("reward_node: fault injection: exiting after %d stored labels", fault_after_);
      std::_Exit(3);
    }
  }
  if (session_->all_answered()) complete_open_round(live);
}

bool RewardLearnerBridge::submit_labels(surf_msgs::SubmitLabels::Request& req, surf_msgs::SubmitLabels::Response& res) {
  std::lock_guard<std::mutex> lock(mutex_);
  for (const auto& label : req.labels) {
    const std::string why = check_label(label);
    if (!why.empty()) {
      res.refused_query_ids.push_back(label.query_id);
      res.refused_reasons.push_back(why);
      refuse(why, Refused::kLabel);
      continue;
    }
    try {
      accept_label(label, true);
    } catch (const std::exception& e) {  // not stored: not acknowledged, the teacher resends
      ROS_ERROR("reward_node: %s", e.what());
      continue;
    }
    res.accepted_query_ids.push_back(label.query_id);
  }
  publish_status();
  if (learner_->round_open()) progress_.publish(teacher_progress(), false);
  return true;
}

surf::LearnerProgress RewardLearnerBridge::teacher_progress() const {
  surf::LearnerProgress p;
  p.round = learner_->rounds();
  p.stage = surf::LearnerStage::kTeacher;
  p.asked = static_cast<int>(session_->open_ids().size());
  p.answered = session_->answered();
  p.stage_seconds = (ros::WallTime::now() - teacher_stage_start_).toSec();
  return p;
}


void RewardLearnerBridge::complete_open_round(bool live) {
  if (live) {
    progress_.publish(teacher_progress(), true);  // all answers in: the teacher stage's length
    learner_->set_progress_sink([this](const surf::LearnerProgress& p) { progress_.publish(p, false); });
  }
  const uint64_t step = session_->open_step();
  const surf::FeedbackRoundStats stats = session_->complete_round();
  learner_->set_progress_sink(nullptr);
  if (live) publish_model();
  last_result_ = surf_msgs::RunFeedbackRound::Response();
  last_result_.ok = true;
  last_result_.result = to_result_msg(stats, step);
  last_result_.result.header.stamp = ros::Time::now();
  last_result_.model = to_model_msg(learner_->ensemble(), session_->model_version(), stats.round, step, config_.task);
  if (live && !run_folder_.empty()) {  // its own folder: the agent's checkpoint/ is replaced as a whole
    std::filesystem::create_directories(run_folder_ + "/reward_node");
    learner_->save(run_folder_ + "/reward_node/");
  }
  // The next asynchronous round, if one is queued.
  if (const std::string error = session_->open_queued(); !error.empty()) {
    ROS_ERROR("reward_node: the queued round cannot open: %s", error.c_str());
  } else if (learner_->round_open()) {
    build_open_round(live);
  }
  if (live)
    ROS_INFO("reward_node: round %d complete: %d labelled of %d, model version %u (%.2f s)", stats.round,
             stats.labelled, stats.asked, session_->model_version(), stats.seconds);
  round_done_.notify_all();
}

void RewardLearnerBridge::save_model_folder(const std::string& folder) {
  std::lock_guard<std::mutex> lock(mutex_);
  std::filesystem::create_directories(folder + "/checkpoint");
  {
    std::ofstream config(folder + "/config.yaml");
    config << "# resolved configuration of the run whose reward model this is (reward_node)\ncommit: " << commit_
           << "\n" << config_.to_yaml();
    if (!config.good()) throw std::runtime_error("cannot write " + folder + "/config.yaml");
  }
  learner_->ensemble().save(folder + "/checkpoint/reward.ckpt");
}

void RewardLearnerBridge::publish_model() {
  surf_msgs::RewardModel m = to_model_msg(learner_->ensemble(), session_->model_version(),
                                          learner_->rounds() > 0 ? learner_->rounds() - 1 : 0, session_->model_step(),
                                          config_.task);
  m.header.stamp = ros::Time::now();
  model_pub_.publish(m);
  if (const auto* net = learner_->coverage_model()) coverage_pub_.publish(*net, m);  // PPE's EXT pairs the two
}

void RewardLearnerBridge::publish_status() {
  surf_msgs::RewardLearnerStatus s;
  s.header.stamp = ros::Time::now();
  s.feedback_round = learner_->rounds();
  s.round_open = learner_->round_open();
  const auto& open = session_->open_ids();
  s.pending_queries = static_cast<uint32_t>(open.size()) - static_cast<uint32_t>(session_->answered());
  s.total_feedback = learner_->total_feedback() + (learner_->round_open() ? open.size() : 0);
  s.labelled_feedback = learner_->labelled_feedback();
  s.budget = config_.feedback.budget;
  s.model_version = session_->model_version();
  s.transitions_stored = session_->next_step();
  s.complete_episodes = learner_->complete_episodes();
  s.labels_accepted = session_->labels_accepted();
  s.labels_refused = session_->refused(Refused::kLabel);
  s.transitions_refused = session_->refused(Refused::kTransitions);
  s.rounds_refused = session_->refused(Refused::kRound);
  s.last_refusal = session_->last_refusal();
  status_pub_.publish(s);
}

}  // namespace surf_reward
