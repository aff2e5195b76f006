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
  active_ = true;
  const auto task = surf::make_task(config_.task);
  obs_dim_ = task->spec().obs_dim;
  action_dim_ = task->spec().action_dim;
  episode_length_ = task->spec().episode_length;
  learner_ = std::make_unique<surf::PreferenceLearner>(config_, obs_dim_, action_dim_, episode_length_,
                                                       surf::learner_stream_seed(config_.seed));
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
      for (const auto& [id, label] : stored_)
        if (int(issued_.at(id).round) == latest) labels_pub_.publish(label);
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
  (what == Refused::kLabel ? labels_refused_ : what == Refused::kTransitions ? transitions_refused_ : rounds_refused_) += 1;
  last_refusal_ = reason;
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
  res.next_step = next_step_;
  return true;
}

std::string RewardLearnerBridge::store_transitions(const surf_msgs::AddTransitions::Request& req, bool live) {
  // Every transition must be well-formed; those already stored (a resend) are skipped, the rest must follow
  // on without a gap.
  size_t first = 0;
  while (first < req.transitions.size() && req.transitions[first].step < next_step_) ++first;
  try {
    for (size_t i = 0; i < req.transitions.size(); ++i) {
      const auto& t = req.transitions[i];
      validate_transition(t, obs_dim_, action_dim_);
      if (i < first) continue;
      const uint64_t expected = next_step_ + (i - first);
      surf::require(t.step == expected, surf::str("transition of step ", t.step, " where step ", expected,
                                                  " was expected (a gap or a reordering)"));
    }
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
    const Eigen::Map<const Eigen::VectorXf> obs(t.obs.data(), obs_dim_), action(t.action.data(), action_dim_);
    learner_->add_step(obs, action, static_cast<float>(t.true_reward), t.done);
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
    ++next_step_;
  }
  return "";
}

bool RewardLearnerBridge::feedback_round(surf_msgs::RunFeedbackRound::Request& req,
                                         surf_msgs::RunFeedbackRound::Response& res) {
  std::unique_lock<std::mutex> lock(mutex_);
  if (req.wait && have_result_ && req.step == result_step_ && !learner_->round_open()) {
    res = last_result_;  // a resend of a completed round
    return true;
  }
  auto fail = [&](const std::string& why) {
    res.ok = false;
    res.error = why;
    refuse(surf::str("feedback round at step ", req.step, ": ", why), Refused::kRound);
    return true;
  };
  const bool known = requested_steps_.count(req.step) > 0;
  if (!req.wait && known) {  // a resend of an asynchronous request: already queued, open or done
    res.ok = true;
    res.result.asked = req.max_queries;
    return true;
  }
  if (req.wait && !queued_rounds_.empty())
    return fail("asynchronous rounds are still queued: a synchronous round cannot overtake them");
  if (req.wait && learner_->round_open() && req.step != open_step_)
    return fail(surf::str("round ", learner_->rounds(), " asked at step ", open_step_, " is still open"));
  if (!known) {
    if (req.step != next_step_)
      return fail(surf::str("asked at step ", req.step, " but the learner has transitions up to step ",
                            next_step_, " (send them first)"));
    if (req.max_queries == 0 || int(req.max_queries) > budget_left())
      return fail(surf::str(req.max_queries, " queries asked, ", budget_left(), " left in the budget"));
    if (const std::string malformed = round_request_error(req); !malformed.empty()) return fail(malformed);
    // A request that cannot open (e.g. no complete episode yet) is refused before the journal records it.
    if (!learner_->round_open())
      if (const std::string why = learner_->round_refusal(int(req.max_queries)); !why.empty()) return fail(why);
    if (journal_) journal_->append(req);  // on disk before anything happens
    const std::string error = request_round(req, true);
    if (!error.empty()) return fail(error);
  }
  if (!req.wait) {
    res.ok = true;
    res.result.asked = req.max_queries;
    return true;
  }
  const int round = learner_->rounds();
  while (ros::ok() && learner_->rounds() <= round) round_done_.wait_for(lock, std::chrono::seconds(1));
  if (learner_->rounds() <= round) return fail("shutting down");
  res = last_result_;
  return true;
}

int RewardLearnerBridge::budget_left() const {
  int asked = learner_->total_feedback() + (learner_->round_open() ? int(open_ids_.size()) : 0);
  for (const auto& q : queued_rounds_) asked += int(q.max_queries);
  return config_.feedback.budget - asked;
}

std::string RewardLearnerBridge::request_round(const surf_msgs::RunFeedbackRound::Request& req, bool live) {
  requested_steps_.insert(req.step);
  if (learner_->round_open()) {  // asynchronous: it opens when the open one is complete
    queued_rounds_.push_back(req);
    if (live)
      ROS_INFO("reward_node: round request at step %lu queued behind the open round",
               static_cast<unsigned long>(req.step));
    return "";
  }
  return open_round(req, live);
}

std::string RewardLearnerBridge::open_round(const surf_msgs::RunFeedbackRound::Request& req, bool live) {
  try {
    const int budget_left = config_.feedback.budget - learner_->total_feedback();
    const surf::reward::SegmentPairs& pairs = learner_->begin_round(int(req.max_queries));
    open_step_ = req.step;
    surf_msgs::QueryRound round;
    round.header.stamp = ros::Time::now();
    round.feedback_round = learner_->rounds();
    round.first_round = learner_->rounds() == 0;
    round.recent_true_returns = req.recent_true_returns;
    round.episode_length = episode_length_;
    round.budget_left = budget_left - pairs.size();
    open_ids_.clear();
    for (int i = 0; i < pairs.size(); ++i) {
      surf_msgs::SegmentPairQuery q = to_query_msg(pairs, i, obs_dim_, send_true_rewards_);
      q.header.stamp = round.header.stamp;
      q.query_id = next_query_id_++;
      q.feedback_round = round.feedback_round;
      q.task = config_.task;
      surf_msgs::set_segment_geometry(q, learner_->segment());
      if (send_states_) attach_states(q);
      issued_[q.query_id] = Issued{round.feedback_round, i};
      open_ids_.push_back(q.query_id);
      round.queries.push_back(std::move(q));
    }
    open_round_msg_ = round;
    if (live) {
      queries_pub_.publish(round);
      ROS_INFO("reward_node: round %u at step %lu: %zu queries out", round.feedback_round,
               static_cast<unsigned long>(req.step), open_ids_.size());
      publish_status();
      teacher_stage_start_ = ros::WallTime::now();
      progress_.publish(teacher_progress(), true);
    }
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

std::string RewardLearnerBridge::check_label(const surf_msgs::PreferenceLabel& label) const {
  const auto issued = issued_.find(label.query_id);
  if (issued == issued_.end()) return surf::str("unknown query id ", label.query_id);
  if (const std::string malformed = label_field_error(label); !malformed.empty()) return malformed;
  if (label.feedback_round != issued->second.round)
    return surf::str("query ", label.query_id, " belongs to round ", issued->second.round, ", not ",
                     label.feedback_round);
  const auto stored = stored_.find(label.query_id);
  if (stored != stored_.end()) {
    if (stored->second.choice == label.choice) return "";  // a resend: acknowledged again
    return surf::str("query ", label.query_id, " already has a different stored answer (", int(stored->second.choice),
                     ")");
  }
  if (!learner_->round_open() || int(issued->second.round) != learner_->rounds())
    return surf::str("round ", issued->second.round, " of query ", label.query_id, " is closed");
  return "";
}

void RewardLearnerBridge::accept_label(const surf_msgs::PreferenceLabel& label, bool live) {
  ++labels_accepted_;
  if (stored_.count(label.query_id)) return;  // a resend of a stored label
  if (live && journal_) journal_->append(label);  // on disk before the answer
  stored_[label.query_id] = label;
  if (live) {
    labels_pub_.publish(label);
    // Fault injection for the restart test: die after storing, before answering (once per marker file).
    if (fault_after_ > 0 && ++fault_count_ >= fault_after_ && !std::filesystem::exists(fault_marker_)) {
      std::ofstream(fault_marker_) << "reward_node crashed on purpose after " << fault_after_ << " labels\n";
      ROS_ERROR("reward_node: fault injection: exiting after %d stored labels", fault_after_);
      std::_Exit(3);
    }
  }
  const bool complete = learner_->round_open() &&
                        std::all_of(open_ids_.begin(), open_ids_.end(), [&](uint64_t id) { return stored_.count(id); });
  if (complete) complete_open_round(live);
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
  p.asked = static_cast<int>(open_ids_.size());
  p.answered = static_cast<int>(
      std::count_if(open_ids_.begin(), open_ids_.end(), [&](uint64_t id) { return stored_.count(id) > 0; }));
  p.stage_seconds = (ros::WallTime::now() - teacher_stage_start_).toSec();
  return p;
}


void RewardLearnerBridge::complete_open_round(bool live) {
  std::vector<surf::teacher::Preference> answers;
  for (uint64_t id : open_ids_) answers.push_back(from_choice(stored_.at(id).choice));
  if (live) {
    progress_.publish(teacher_progress(), true);  // all answers in: the teacher stage's length
    learner_->set_progress_sink([this](const surf::LearnerProgress& p) { progress_.publish(p, false); });
  }
  const surf::FeedbackRoundStats stats = learner_->complete_round(answers);
  learner_->set_progress_sink(nullptr);
  model_step_ = open_step_;
  ++model_version_;
  if (live) publish_model();
  last_result_ = surf_msgs::RunFeedbackRound::Response();
  last_result_.ok = true;
  last_result_.result = to_result_msg(stats, open_step_);
  last_result_.result.header.stamp = ros::Time::now();
  last_result_.model = to_model_msg(learner_->ensemble(), model_version_, stats.round, open_step_, config_.task);
  have_result_ = true;
  result_step_ = open_step_;
  open_ids_.clear();
  if (live && !run_folder_.empty()) {  // its own folder: the agent's checkpoint/ is replaced as a whole
    std::filesystem::create_directories(run_folder_ + "/reward_node");
    learner_->save(run_folder_ + "/reward_node/");
  }
  if (!queued_rounds_.empty()) {  // the next asynchronous round
    const auto next = queued_rounds_.front();
    queued_rounds_.pop_front();
    const std::string error = open_round(next, live);
    if (!error.empty())
      ROS_ERROR("reward_node: the queued round of step %lu cannot open: %s",
                static_cast<unsigned long>(next.step), error.c_str());
  }
  if (live)
    ROS_INFO("reward_node: round %d complete: %d labelled of %d, model version %u (%.2f s)", stats.round,
             stats.labelled, stats.asked, model_version_, stats.seconds);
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
  surf_msgs::RewardModel m = to_model_msg(learner_->ensemble(), model_version_,
                                          learner_->rounds() > 0 ? learner_->rounds() - 1 : 0, model_step_,
                                          config_.task);
  m.header.stamp = ros::Time::now();
  model_pub_.publish(m);
}

void RewardLearnerBridge::publish_status() {
  surf_msgs::RewardLearnerStatus s;
  s.header.stamp = ros::Time::now();
  s.feedback_round = learner_->rounds();
  s.round_open = learner_->round_open();
  s.pending_queries = static_cast<uint32_t>(
      std::count_if(open_ids_.begin(), open_ids_.end(), [&](uint64_t id) { return !stored_.count(id); }));
  s.total_feedback = learner_->total_feedback() + (learner_->round_open() ? open_ids_.size() : 0);
  s.labelled_feedback = learner_->labelled_feedback();
  s.budget = config_.feedback.budget;
  s.model_version = model_version_;
  s.transitions_stored = next_step_;
  s.complete_episodes = learner_->complete_episodes();
  s.labels_accepted = labels_accepted_;
  s.labels_refused = labels_refused_;
  s.transitions_refused = transitions_refused_;
  s.rounds_refused = rounds_refused_;
  s.last_refusal = last_refusal_;
  status_pub_.publish(s);
}

}  // namespace surf_reward
