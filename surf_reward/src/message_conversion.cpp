#include "surf_reward/message_conversion.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include "surf/common/check.h"

namespace surf_reward {
namespace {

using surf::require;
using surf::str;

surf_msgs::Segment to_segment(const surf::reward::Matrix& features, const surf::reward::Matrix& rewards, int i,
                              int length, int obs_dim, bool with_rewards) {
  surf_msgs::Segment s;
  const int feature_dim = static_cast<int>(features.cols());
  s.steps = length;
  s.obs_dim = obs_dim;
  s.action_dim = feature_dim - obs_dim;
  s.obs.reserve(size_t(length) * obs_dim);
  s.action.reserve(size_t(length) * s.action_dim);
  for (int t = 0; t < length; ++t) {
    const auto row = features.row(int64_t(i) * length + t);
    for (int k = 0; k < obs_dim; ++k) s.obs.push_back(row(k));
    for (int k = obs_dim; k < feature_dim; ++k) s.action.push_back(row(k));
    if (with_rewards) s.true_reward.push_back(rewards(i, t));
  }
  return s;
}

void copy_segment(const surf_msgs::Segment& s, const std::string& which, uint64_t id, int length, int obs_dim,
                  int action_dim, surf::reward::Matrix& features, surf::reward::Matrix& rewards, int i) {
  require(int(s.steps) == length && int(s.obs_dim) == obs_dim && int(s.action_dim) == action_dim,
          str("query ", id, ": ", which, " segment is ", s.steps, " steps of obs ", s.obs_dim, " / action ",
              s.action_dim, ", expected ", length, " / ", obs_dim, " / ", action_dim));
  require(s.obs.size() == size_t(length) * obs_dim && s.action.size() == size_t(length) * action_dim,
          str("query ", id, ": ", which, " segment arrays have ", s.obs.size(), " obs / ", s.action.size(),
              " action values, expected ", length * obs_dim, " / ", length * action_dim));
  require(s.true_reward.size() == size_t(length),
          str("query ", id, ": ", which, " segment has ", s.true_reward.size(), " true rewards, expected ", length,
              " (queries for a human teacher carry none and cannot be trained on without them)"));
  for (int t = 0; t < length; ++t) {
    auto row = features.row(int64_t(i) * length + t);
    for (int k = 0; k < obs_dim; ++k) row(k) = s.obs[size_t(t) * obs_dim + k];
    for (int k = 0; k < action_dim; ++k) row(obs_dim + k) = s.action[size_t(t) * action_dim + k];
    rewards(i, t) = s.true_reward[t];
  }
}

bool all_finite(const std::vector<float>& v) {
  for (float x : v)
    if (!std::isfinite(x)) return false;
  return true;
}

// A private temporary path for the checkpoint bytes (the core's format is file-based).
std::string temporary_path(const char* what) {
  static int counter = 0;
  return (std::filesystem::temp_directory_path() /
          str("surf_", what, "_", ::getpid(), "_", counter++, ".ckpt"))
      .string();
}

}  // namespace

surf_msgs::SegmentPairQuery to_query_msg(const surf::reward::SegmentPairs& pairs, int i, int obs_dim,
                                         bool with_true_rewards) {
  require(i >= 0 && i < pairs.size(), str("to_query_msg: pair ", i, " of ", pairs.size()));
  require(obs_dim > 0 && obs_dim < pairs.feature_dim, str("to_query_msg: obs_dim ", obs_dim));
  surf_msgs::SegmentPairQuery q;
  q.first = to_segment(pairs.first, pairs.reward_first, i, pairs.length, obs_dim, with_true_rewards);
  q.second = to_segment(pairs.second, pairs.reward_second, i, pairs.length, obs_dim, with_true_rewards);
  if (!pairs.origins.empty()) {
    const auto& o = pairs.origins.at(i);
    q.first.episode = static_cast<uint32_t>(o.episode_first);
    q.first.start_step = static_cast<uint32_t>(o.start_first);
    q.second.episode = static_cast<uint32_t>(o.episode_second);
    q.second.start_step = static_cast<uint32_t>(o.start_second);
  }
  return q;
}

surf::reward::SegmentPairs from_query_msgs(const std::vector<surf_msgs::SegmentPairQuery>& queries) {
  require(!queries.empty(), "from_query_msgs: no queries");
  const auto& s0 = queries.front().first;
  const int length = static_cast<int>(s0.steps), obs_dim = static_cast<int>(s0.obs_dim),
            action_dim = static_cast<int>(s0.action_dim);
  require(length > 0 && obs_dim > 0 && action_dim > 0,
          str("query ", queries.front().query_id, ": empty segment shape"));
  // The shape is only believed once the first segment's arrays have it: the pairs are allocated from it.
  require(s0.obs.size() == size_t(s0.steps) * s0.obs_dim && s0.action.size() == size_t(s0.steps) * s0.action_dim,
          str("query ", queries.front().query_id, ": first segment claims ", s0.steps, " steps of obs ", s0.obs_dim,
              " / action ", s0.action_dim, " but holds ", s0.obs.size(), " / ", s0.action.size(), " values"));
  surf::reward::SegmentPairs pairs(static_cast<int>(queries.size()), length, obs_dim + action_dim);
  for (size_t i = 0; i < queries.size(); ++i) {
    const auto& q = queries[i];
    copy_segment(q.first, "first", q.query_id, length, obs_dim, action_dim, pairs.first, pairs.reward_first, int(i));
    copy_segment(q.second, "second", q.query_id, length, obs_dim, action_dim, pairs.second, pairs.reward_second,
                 int(i));
    pairs.origins.push_back({q.first.episode, q.first.start_step, q.second.episode, q.second.start_step});
  }
  pairs.validate();
  return pairs;
}

void validate_transition(const surf_msgs::Transition& t, int obs_dim, int action_dim) {
  require(t.obs.size() == size_t(obs_dim) && t.next_obs.size() == size_t(obs_dim) &&
              t.action.size() == size_t(action_dim),
          str("transition of step ", t.step, ": obs / next_obs / action have ", t.obs.size(), " / ",
              t.next_obs.size(), " / ", t.action.size(), " values, expected ", obs_dim, " / ", obs_dim, " / ",
              action_dim));
  require(all_finite(t.obs) && all_finite(t.next_obs) && all_finite(t.action) && std::isfinite(t.true_reward) &&
              std::isfinite(t.model_reward),
          str("transition of step ", t.step, ": NaN or infinite value"));
  for (float a : t.action)
    require(std::abs(a) <= 1.0f + 1e-6f, str("transition of step ", t.step, ": action entry ", a, " outside [-1, 1]"));
  require(!t.time_limit || t.done, str("transition of step ", t.step, ": time_limit without done"));
  const surf_msgs::SimState& s = t.state;
  for (const std::vector<double>* values : {&s.qpos, &s.qvel, &s.act, &s.ctrl, &s.qacc_warmstart, &s.qfrc_applied,
                                            &s.xfrc_applied, &s.mocap_pos, &s.mocap_quat, &s.userdata,
                                            &s.sensordata}) {
    require(values->size() <= kMaxStateValues,
            str("transition of step ", t.step, ": a state array of ", values->size(), " values (at most ",
                kMaxStateValues, ")"));
    for (double v : *values)
      require(std::isfinite(v), str("transition of step ", t.step, ": NaN or infinite value in its state"));
  }
  require(std::isfinite(s.time), str("transition of step ", t.step, ": state time is NaN or infinite"));
}

std::string label_field_error(const surf_msgs::PreferenceLabel& label) {
  if (label.choice > surf_msgs::PreferenceLabel::SKIP) return str("choice ", int(label.choice), " is undefined");
  if (label.teacher_kind > surf_msgs::PreferenceLabel::TEACHER_EXTERNAL)
    return str("teacher kind ", int(label.teacher_kind), " is undefined");
  if (label.teacher_id.size() > kMaxTeacherIdLength)
    return str("teacher_id of ", label.teacher_id.size(), " bytes (at most ", kMaxTeacherIdLength, ")");
  return "";
}

surf::RoundRequest to_round_request(const surf_msgs::RunFeedbackRound::Request& request) {
  surf::RoundRequest r;
  r.step = request.step;
  r.max_queries = static_cast<int>(std::min<uint32_t>(request.max_queries, 1u << 30));
  r.recent_true_returns = request.recent_true_returns;
  r.wait = request.wait;
  return r;
}

std::string round_request_error(const surf_msgs::RunFeedbackRound::Request& request) {
  if (request.recent_true_returns.size() > kMaxRecentReturns)
    return str(request.recent_true_returns.size(), " recent_true_returns (at most ", kMaxRecentReturns, ")");
  for (double r : request.recent_true_returns)
    if (!std::isfinite(r)) return "recent_true_returns contains NaN or infinity";
  return "";
}

surf_msgs::RewardModel to_model_msg(const surf::reward::RewardEnsemble& ensemble, uint32_t version,
                                    uint32_t feedback_round, uint64_t step, const std::string& task) {
  surf_msgs::RewardModel m;
  m.version = version;
  m.feedback_round = feedback_round;
  m.step = step;
  m.task = task;
  m.obs_dim = static_cast<uint32_t>(ensemble.config().obs_dim);
  m.action_dim = static_cast<uint32_t>(ensemble.config().action_dim);
  m.format = kRewardModelFormat;
  const std::string path = temporary_path("model_out");
  ensemble.save(path);
  std::ifstream file(path, std::ios::binary);
  m.data.assign(std::istreambuf_iterator<char>(file), std::istreambuf_iterator<char>());
  std::filesystem::remove(path);
  require(!m.data.empty(), "to_model_msg: the ensemble checkpoint is empty");
  return m;
}

void load_model_msg(const surf_msgs::RewardModel& model, const std::string& task,
                    surf::reward::RewardEnsemble& ensemble) {
  require(model.format == kRewardModelFormat,
          str("reward model ", model.version, ": format '", model.format, "', expected '", kRewardModelFormat, "'"));
  require(model.task == task, str("reward model ", model.version, " was trained on ", model.task, ", not ", task));
  require(int(model.obs_dim) == ensemble.config().obs_dim && int(model.action_dim) == ensemble.config().action_dim,
          str("reward model ", model.version, ": obs/action dims ", model.obs_dim, "/", model.action_dim,
              ", expected ", ensemble.config().obs_dim, "/", ensemble.config().action_dim));
  const std::string path = temporary_path("model_in");
  {
    std::ofstream file(path, std::ios::binary | std::ios::trunc);
    file.write(reinterpret_cast<const char*>(model.data.data()), std::streamsize(model.data.size()));
    require(bool(file), str("load_model_msg: cannot write ", path));
  }
  try {
    ensemble.load(path);
  } catch (...) {
    std::filesystem::remove(path);
    throw;
  }
  std::filesystem::remove(path);
}

surf_msgs::FeedbackRoundResult to_result_msg(const surf::FeedbackRoundStats& r, uint64_t step) {
  surf_msgs::FeedbackRoundResult m;  // the caller stamps it
  m.feedback_round = r.round;
  m.step = step;
  m.asked = r.asked;
  m.labelled = r.labelled;
  m.total_feedback = r.total_feedback;
  m.labelled_feedback = r.labelled_feedback;
  m.unlabelled_pairs = r.unlabelled_pairs;
  m.teacher_agreement = r.teacher_agreement;
  m.reward_steps = r.update.steps;
  m.reward_epochs = r.update.epochs;
  m.train_accuracy = r.update.accuracy;
  m.labelled_loss = r.update.labelled_loss;
  m.unlabelled_loss = r.update.unlabelled_loss;
  m.confident_fraction = r.update.confident_fraction;
  m.seconds = r.seconds;
  m.model_accuracy_before = r.model_accuracy_before;
  m.model_accuracy_after = r.model_accuracy_after;
  m.query_model_accuracy = r.query_model_accuracy;
  m.query_reward_gap = r.query_reward_gap;
  m.query_episode_age = r.query_episode_age;
  m.label_distance = r.label_distance;
  return m;
}

surf::FeedbackRoundStats from_result_msg(const surf_msgs::FeedbackRoundResult& r) {
  surf::FeedbackRoundStats s;
  s.round = static_cast<int>(r.feedback_round);
  s.asked = static_cast<int>(r.asked);
  s.labelled = static_cast<int>(r.labelled);
  s.total_feedback = static_cast<int>(r.total_feedback);
  s.labelled_feedback = static_cast<int>(r.labelled_feedback);
  s.unlabelled_pairs = static_cast<int>(r.unlabelled_pairs);
  s.teacher_agreement = r.teacher_agreement;
  s.update.steps = static_cast<int64_t>(r.reward_steps);
  s.update.epochs = static_cast<int>(r.reward_epochs);
  s.update.accuracy = r.train_accuracy;
  s.update.labelled_loss = r.labelled_loss;
  s.update.unlabelled_loss = r.unlabelled_loss;
  s.update.confident_fraction = r.confident_fraction;
  s.seconds = r.seconds;
  s.model_accuracy_before = r.model_accuracy_before;
  s.model_accuracy_after = r.model_accuracy_after;
  s.query_model_accuracy = r.query_model_accuracy;
  s.query_reward_gap = r.query_reward_gap;
  s.query_episode_age = r.query_episode_age;
  s.label_distance = r.label_distance;
  return s;
}

surf_msgs::RewardLearnerProgress to_progress_msg(const surf::LearnerProgress& p, int rounds_planned) {
  surf_msgs::RewardLearnerProgress m;
  m.feedback_round = static_cast<uint32_t>(p.round);
  m.rounds_planned = static_cast<uint32_t>(rounds_planned);
  m.stage = p.stage == surf::LearnerStage::kTeacher ? surf_msgs::RewardLearnerProgress::STAGE_TEACHER
                                                    : surf_msgs::RewardLearnerProgress::STAGE_TRAINING;
  m.asked = static_cast<uint32_t>(p.asked);
  m.answered = static_cast<uint32_t>(p.answered);
  m.steps_done = static_cast<uint64_t>(p.steps_done);
  m.steps_planned = static_cast<uint64_t>(p.steps_planned);
  m.accuracy = p.accuracy;
  m.stage_seconds = p.stage_seconds;
  m.eta_seconds = p.eta_seconds();
  return m;
}

surf::LearnerProgress from_progress_msg(const surf_msgs::RewardLearnerProgress& m) {
  surf::LearnerProgress p;
  p.round = static_cast<int>(m.feedback_round);
  p.stage = m.stage == surf_msgs::RewardLearnerProgress::STAGE_TRAINING ? surf::LearnerStage::kTraining
                                                                        : surf::LearnerStage::kTeacher;
  p.asked = static_cast<int>(m.asked);
  p.answered = static_cast<int>(m.answered);
  p.steps_done = static_cast<int64_t>(m.steps_done);
  p.steps_planned = static_cast<int64_t>(m.steps_planned);
  p.accuracy = m.accuracy;
  p.stage_seconds = m.stage_seconds;
  return p;
}

}  // namespace surf_reward
