#include "pixel_label_exchange.h"

#include <surf_msgs/RewardLearnerProgress.h>
#include <surf_msgs/RewardLearnerStatus.h>
#include <surf_msgs/preference_choice.h>
#include <surf_msgs/segment_geometry.h>

#include <filesystem>
#include <stdexcept>

#include "surf/common/check.h"
#include "surf_reward/message_conversion.h"
#include "surf_sim/sim_state_conversion.h"

namespace surf_agent {

PixelLabelExchange::PixelLabelExchange(ros::NodeHandle& nh, const surf::Experiment& experiment,
                                       const PixelLabelExchangeOptions& o)
    // Queries come from the latest feedback.pool complete episodes; the open one becomes one of them.
    : experiment_(experiment), options_(o), states_(static_cast<size_t>(experiment.config().feedback.pool) + 1) {
  const auto& c = experiment.config();
  rounds_planned_ = c.feedback.per_round > 0 ? (c.feedback.budget + c.feedback.per_round - 1) / c.feedback.per_round : 0;
  next_round_ = static_cast<uint32_t>(experiment.pixel_rounds());
  queries_pub_ = nh.advertise<surf_msgs::QueryRound>(o.queries_topic, 1, /*latch=*/true);
  labels_pub_ = nh.advertise<surf_msgs::PreferenceLabel>(o.labels_topic, 1000);
  status_pub_ = nh.advertise<surf_msgs::RewardLearnerStatus>(o.status_topic, 10, /*latch=*/true);
  progress_pub_ = nh.advertise<surf_msgs::RewardLearnerProgress>(o.progress_topic, 10, /*latch=*/true);
  submit_srv_ = nh.advertiseService(o.submit_service, &PixelLabelExchange::submit, this);
  last_status_ = ros::WallTime::now();
  publish_status();
}

void PixelLabelExchange::record_step(uint64_t episode, int episode_step, const float* obs, int obs_dim,
                                     const surf_msgs::SimState& state_before) {
  states_.record(episode, episode_step, obs, obs_dim, surf_sim::from_msg(state_before));
}

void PixelLabelExchange::save_states(const std::string& checkpoint_folder) const {
  states_.save(checkpoint_folder + "/" + kStatesFile);
}

void PixelLabelExchange::load_states(const std::string& checkpoint_folder) {
  const std::string path = checkpoint_folder + "/" + kStatesFile;
  if (!std::filesystem::exists(path)) {
    ROS_WARN("agent: %s has no %s (a checkpoint from before it was saved): queries from the episodes before "
             "this resume carry no simulator states", checkpoint_folder.c_str(), kStatesFile);
    return;
  }
  states_.load(path);
  ROS_INFO("agent: the states of %zu recent episodes are back from %s (for the GUI's clips)", states_.episodes(),
           path.c_str());
}

surf_msgs::Segment PixelLabelExchange::segment(const surf::rl::FrameReplay& replay, const surf::PixelQuerySpec& spec,
                                               const surf::PixelSegment& s) const {
  // Not surf_reward::to_query_msg: that cuts state features out of SegmentPairs; a pixel pair is an (episode,
  // start) index into the frame replay, whose entry t holds the action of episode step t - 1.
  const auto& episodes = replay.episodes();
  const surf::rl::FrameReplay::Episode* ep = nullptr;
  for (const auto& e : episodes) if (e.id == s.episode_id) ep = &e;
  if (!ep) throw std::runtime_error(surf::str("pixel query: episode ", s.episode_id, " is not in the frame replay"));
  const int length = spec.stored_steps(), da = replay.config().action_dim;
  surf_msgs::Segment m;
  m.episode = static_cast<uint32_t>(s.episode_id);
  m.start_step = static_cast<uint32_t>(s.start - 1);
  m.steps = static_cast<uint32_t>(length);
  m.action_dim = static_cast<uint32_t>(da);
  // Both or neither: states and observations for every step of the segment, or none.
  const surf::PixelQueryStates::Episode* log = states_.covering(s.episode_id, s.start - 1, length);
  if (log) m.obs_dim = static_cast<uint32_t>(log->obs_dim);
  for (int i = 0; i < length; ++i) {
    const int t = s.start + i;
    for (int a = 0; a < da; ++a) m.action.push_back(ep->action[static_cast<size_t>(t) * da + a]);
    if (options_.send_true_rewards) m.true_reward.push_back(ep->true_reward[static_cast<size_t>(t)]);
    if (!log) continue;
    m.states.push_back(surf_sim::to_msg(log->states[static_cast<size_t>(t - 1)]));
    m.obs.insert(m.obs.end(), log->obs.begin() + static_cast<std::ptrdiff_t>(t - 1) * log->obs_dim,
                 log->obs.begin() + static_cast<std::ptrdiff_t>(t) * log->obs_dim);
  }
  return m;
}

std::vector<int> PixelLabelExchange::label(const surf::PixelLabelRequest& request) {
  const auto& pairs = *request.pairs;
  const uint32_t round = static_cast<uint32_t>(request.round);
  // Ids 1, 2, ... in the order asked: the same after a resume (the count asked is in the checkpoint).
  const uint64_t first_id = static_cast<uint64_t>(experiment_.total_feedback()) + 1;
  book_.open(round, first_id, static_cast<int>(pairs.size()));
  next_round_ = round;
  surf_msgs::QueryRound msg;
  msg.header.stamp = ros::Time::now();
  msg.feedback_round = round;
  msg.first_round = round == 0;
  // In the segments' steps: agent steps (a scripted teacher's threshold margin is mean return * H / this).
  msg.episode_length = static_cast<uint32_t>(experiment_.pixel_env()->episode_length());
  if (options_.send_true_rewards)  // an outside scripted teacher's thresholds (a human never gets them)
    msg.recent_true_returns.assign(experiment_.recent_true_returns().begin(), experiment_.recent_true_returns().end());
  msg.budget_left = static_cast<uint32_t>(std::max(0, request.budget_left));
  surf::SegmentGeometry geometry;
  geometry.label_steps = request.spec->label_steps;
  geometry.margin = request.spec->shift;
  int without_states = 0;
  for (size_t i = 0; i < pairs.size(); ++i) {
    surf_msgs::SegmentPairQuery q;
    q.header.stamp = msg.header.stamp;
    q.query_id = first_id + i;
    q.feedback_round = round;
    q.task = experiment_.config().task;
    q.first = segment(*request.replay, *request.spec, pairs[i].first);
    q.second = segment(*request.replay, *request.spec, pairs[i].second);
    without_states += (q.first.states.empty() ? 1 : 0) + (q.second.states.empty() ? 1 : 0);
    surf_msgs::set_segment_geometry(q, geometry);
    msg.queries.push_back(std::move(q));
  }
  queries_pub_.publish(msg);
  ROS_INFO("agent: pixel session %u at step %ld: %zu queries out (ids %lu..%lu) for the teacher", round,
           static_cast<long>(experiment_.step_count()), pairs.size(), static_cast<unsigned long>(first_id),
           static_cast<unsigned long>(first_id + pairs.size() - 1));
  if (without_states > 0)
    ROS_WARN("agent: %d segments come from episodes whose states this agent does not hold (begun before a "
             "resume from a checkpoint without them): the GUI cannot render them; the teacher can still answer or "
             "skip", without_states);
  stage_start_ = ros::WallTime::now();
  publish_status();
  publish_progress();
  int reported = -1;
  ros::WallTime last_log;
  while (book_.pending() > 0) {
    if (!ros::ok()) throw std::runtime_error("shut down while waiting for the teacher's labels");
    ros::spinOnce();
    const int answered = book_.answered();
    if (answered != reported || (ros::WallTime::now() - last_log).toSec() >= options_.wait_log_period) {
      if (answered < static_cast<int>(pairs.size()))
        ROS_INFO("agent: waiting for the teacher: %d of %zu answered", answered, pairs.size());
      reported = answered;
      last_log = ros::WallTime::now();
    }
    publish_status_if_due();
    ros::WallDuration(0.01).sleep();
  }
  std::vector<int> labels = book_.close();
  int skipped = 0;
  for (int y : labels) skipped += y == surf::kPixelNoLabel ? 1 : 0;
  ROS_INFO("agent: pixel session %u: %zu answered, %d of them SKIP or EQUAL (not trained on: the pixel loss "
           "takes hard labels only; they count against the budget)", round, labels.size(), skipped);
  next_round_ = round + 1;
  publish_status();
  return labels;
}

std::string PixelLabelExchange::check(const surf_msgs::PreferenceLabel& label) const {
  if (const std::string malformed = surf_reward::label_field_error(label); !malformed.empty()) return malformed;
  return book_.check(label.query_id, label.feedback_round, surf_msgs::from_choice(label.choice));
}

bool PixelLabelExchange::submit(surf_msgs::SubmitLabels::Request& req, surf_msgs::SubmitLabels::Response& res) {
  for (const auto& label : req.labels) {
    const std::string why = check(label);
    if (!why.empty()) {
      res.refused_query_ids.push_back(label.query_id);
      res.refused_reasons.push_back(why);
      book_.refuse(why);
      ROS_WARN("agent: label for query %lu refused: %s", static_cast<unsigned long>(label.query_id), why.c_str());
      continue;
    }
    if (book_.accept(label.query_id, surf_msgs::from_choice(label.choice)))
      labels_pub_.publish(label);  // a new answer, as it came; recorded into run.bag (record_topics)
    res.accepted_query_ids.push_back(label.query_id);
  }
  publish_status();
  if (book_.is_open()) publish_progress();
  return true;
}

void PixelLabelExchange::on_learner_progress(const surf::LearnerProgress& p) {
  progress_pub_.publish(surf_reward::to_progress_msg(p, rounds_planned_));
}

void PixelLabelExchange::publish_progress() {
  surf::LearnerProgress p;
  p.round = static_cast<int>(book_.round());
  p.stage = surf::LearnerStage::kTeacher;
  p.asked = static_cast<int>(book_.open_ids().size());
  p.answered = book_.answered();
  p.stage_seconds = (ros::WallTime::now() - stage_start_).toSec();
  progress_pub_.publish(surf_reward::to_progress_msg(p, rounds_planned_));
}

void PixelLabelExchange::publish_status_if_due() {
  if ((ros::WallTime::now() - last_status_).toSec() >= options_.status_period) publish_status();
}

void PixelLabelExchange::publish_status() {
  last_status_ = ros::WallTime::now();
  const auto& c = experiment_.config();
  surf_msgs::RewardLearnerStatus s;
  s.header.stamp = ros::Time::now();
  s.feedback_round = next_round_;
  s.round_open = book_.is_open();
  s.pending_queries = static_cast<uint32_t>(book_.is_open() ? book_.pending() : 0);
  // Asked so far, the open session included (the experiment counts a session once its training starts).
  s.total_feedback = static_cast<uint32_t>(experiment_.total_feedback() + (book_.is_open() ? book_.open_ids().size() : 0));
  s.labelled_feedback = static_cast<uint32_t>(experiment_.labelled_feedback());
  s.budget = static_cast<uint32_t>(c.feedback.budget);
  s.model_version = static_cast<uint32_t>(experiment_.pixel_rounds());
  s.transitions_stored = static_cast<uint64_t>(experiment_.step_count());
  s.complete_episodes = static_cast<uint32_t>(states_.episodes());  // the episodes whose states are held
  s.labels_accepted = book_.accepted_count();
  s.labels_refused = book_.refused_count();
  s.last_refusal = book_.last_refusal();
  status_pub_.publish(s);
}

}  // namespace surf_agent
