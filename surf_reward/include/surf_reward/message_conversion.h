// surf_core reward-learning data <-> surf_msgs: query rounds, labels, transitions and reward-model snapshots.
// Shared by reward_node, train_offline, agent_node and tests. Every from_* function checks sizes and finiteness
// and throws std::invalid_argument naming the problem (a malformed message never reaches the core).
#pragma once

#include <surf_msgs/FeedbackRoundResult.h>
#include <surf_msgs/RewardLearnerProgress.h>
#include <surf_msgs/PreferenceLabel.h>
#include <surf_msgs/RewardModel.h>
#include <surf_msgs/RunFeedbackRound.h>
#include <surf_msgs/SegmentPairQuery.h>
#include <surf_msgs/Transition.h>
#include <surf_msgs/preference_choice.h>

#include <cstdint>
#include <string>
#include <vector>

#include "surf/loop/learner_session.h"
#include "surf/loop/reward_learning.h"
#include "surf/reward/reward_ensemble.h"
#include "surf/reward/segment_pairs.h"
#include "surf/teacher/preference.h"

namespace surf_reward {

// Pair i of `pairs` as a query (features split into obs / action by obs_dim). `with_true_rewards` fills the
// segments' true_reward (scripted teachers); states are left empty (the caller adds them when it has them).
surf_msgs::SegmentPairQuery to_query_msg(const surf::reward::SegmentPairs& pairs, int i, int obs_dim,
                                         bool with_true_rewards);

// The pairs of `queries` (all of the same shape, true rewards present) as core SegmentPairs, origins from the
// segments' episode / start_step.
surf::reward::SegmentPairs from_query_msgs(const std::vector<surf_msgs::SegmentPairQuery>& queries);

// PreferenceLabel choice <-> core preference (an unknown choice throws): shared with the teacher packages.
using surf_msgs::from_choice;
using surf_msgs::to_choice;

// Checks a transition against the dimensions (obs, action, next_obs sizes, finite values, |action| <= 1 + eps)
// and its simulator state, when it carries one (finite, each array at most kMaxStateValues).
void validate_transition(const surf_msgs::Transition& t, int obs_dim, int action_dim);

// Why a label's own fields are malformed ("" = they are not): an undefined choice or teacher kind, a teacher_id
// longer than kMaxTeacherIdLength. Whether its query id and round are right is the learner's to say.
std::string label_field_error(const surf_msgs::PreferenceLabel& label);

// Why a feedback-round request's fields are malformed ("" = they are not): more than kMaxRecentReturns returns,
// or NaN / infinite ones. Its step and query count are the learner's to judge.
std::string round_request_error(const surf_msgs::RunFeedbackRound::Request& request);
// The request as surf_core's LearnerSession takes it (max_queries clamped to int).
surf::RoundRequest to_round_request(const surf_msgs::RunFeedbackRound::Request& request);

constexpr size_t kMaxStateValues = 1 << 16;    // per SimState array; the largest task state has a few hundred
constexpr size_t kMaxTeacherIdLength = 256;    // bytes, journaled with every label
constexpr size_t kMaxRecentReturns = 100;      // the agent sends the last 10

// A reward-model snapshot: the ensemble's checkpoint bytes (format "surf_core/reward_ensemble").
surf_msgs::RewardModel to_model_msg(const surf::reward::RewardEnsemble& ensemble, uint32_t version,
                                    uint32_t feedback_round, uint64_t step, const std::string& task);
// Loads a snapshot into `ensemble` (same architecture; the checkpoint's checks apply). Throws on a wrong format,
// task or dimensions, or corrupt data.
void load_model_msg(const surf_msgs::RewardModel& model, const std::string& task,
                    surf::reward::RewardEnsemble& ensemble);

// A feedback round's figures <-> FeedbackRoundResult (the header is left to the caller).
surf_msgs::FeedbackRoundResult to_result_msg(const surf::FeedbackRoundStats& stats, uint64_t step);
surf::FeedbackRoundStats from_result_msg(const surf_msgs::FeedbackRoundResult& result);

// A learner's progress inside a round (issue 22), and back.
surf_msgs::RewardLearnerProgress to_progress_msg(const surf::LearnerProgress& progress, int rounds_planned);
surf::LearnerProgress from_progress_msg(const surf_msgs::RewardLearnerProgress& msg);

constexpr const char* kRewardModelFormat = "surf_core/reward_ensemble";

}  // namespace surf_reward
