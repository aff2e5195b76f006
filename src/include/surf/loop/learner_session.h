// The protocol state of a reward learner that serves an agent and teachers in other processes (reward_node):
// which steps it holds, which round requests it has seen, which queries it issued under which ids, which labels
// it stored, and the rules that make every call idempotent (a resend after a lost answer, a replayed journal, a
// resumed agent). ROS-free: reward_node's bridge translates messages into these calls and keeps only parameters,
// publishers, services, the journal and the simulator states of the held episodes.
#pragma once

#include <cstdint>
#include <deque>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "surf/loop/preference_learner.h"
#include "surf/teacher/preference.h"

namespace surf {

// A feedback round the agent asks for at `step` (the learner must hold exactly the steps before it).
struct RoundRequest {
  uint64_t step = 0;
  int max_queries = 0;
  std::vector<double> recent_true_returns;  // the scripted teachers' thresholds
  bool wait = true;                         // synchronous: the answer comes with the trained model
};

// What to do with a round request, by the rules of RunFeedbackRound.
enum class RoundDecision {
  kAnswerLast,   // a resend of the last completed synchronous round: answer it again
  kAcknowledge,  // an asynchronous request already seen (queued, open or done): acknowledge, nothing else
  kWait,         // the open round this request asked for before: wait for it
  kOpen,         // new and valid: record it, then request_round()
  kRefuse,       // `reason` says why
};

// One open query: its id and round, and its position among the round's pairs.
struct IssuedQuery {
  uint32_t round = 0;
  int index = 0;
};

class LearnerSession {
 public:
  // `learner` must outlive the session and receive nothing but through it.
  LearnerSession(PreferenceLearner& learner, int budget);

  // Transitions, in step order. The steps of a batch: how many lead it that are already held (a resend, skipped),
  // or why it cannot be stored (a gap or a reordering after them).
  std::string check_steps(const std::vector<uint64_t>& steps, size_t* already_held) const;
  // Stores the next step (its step number must be next_step()).
  void store_step(const float* obs, const float* action, float true_reward, bool done);
  uint64_t next_step() const { return next_step_; }

  // Round requests.
  RoundDecision decide(const RoundRequest& request, std::string* reason) const;
  // Opens the round now, or queues it behind the open one (asynchronous); "" or why it could not open.
  std::string request_round(const RoundRequest& request, bool* opened);
  int budget_left() const;  // queries not yet asked, open or queued
  bool round_open() const { return learner_.round_open(); }
  uint64_t open_step() const { return open_step_; }
  const RoundRequest& open_request() const { return open_request_; }
  // The open round's query ids, in the order of learner().open_queries().
  const std::vector<uint64_t>& open_ids() const { return open_ids_; }
  int answered() const;  // open queries with a stored label
  bool has_result() const { return have_result_; }
  uint64_t result_step() const { return result_step_; }

  // Labels (fields already validated: a defined choice). "" if storable (or a resend of the stored answer).
  std::string check_label(uint64_t query_id, uint32_t round, teacher::Preference choice) const;
  // Stores a checked label; true when it was new (not a resend) and so belongs in the journal.
  bool accept_label(uint64_t query_id, teacher::Preference choice);
  bool all_answered() const;  // the open round can be completed
  const IssuedQuery* issued(uint64_t query_id) const;
  bool stored(uint64_t query_id) const { return stored_.count(query_id) > 0; }

  // Trains on the open round's answers and closes it; the model version advances.
  FeedbackRoundStats complete_round();
  // After complete_round (and after saving the learner, which cannot be saved with a round open): opens the next
  // queued asynchronous round, if any. "" when none was queued or it opened.
  std::string open_queued();
  uint32_t model_version() const { return model_version_; }
  uint64_t model_step() const { return model_step_; }  // the step of the round that trained the model

  // Refusals (never reset during a run).
  enum class Refused { kLabel, kTransitions, kRound };
  void refuse(const std::string& reason, Refused what);
  uint32_t labels_accepted() const { return labels_accepted_; }
  uint32_t refused(Refused what) const;
  const std::string& last_refusal() const { return last_refusal_; }

  PreferenceLearner& learner() { return learner_; }
  const PreferenceLearner& learner() const { return learner_; }

 private:
  std::string open_round(const RoundRequest& request);

  PreferenceLearner& learner_;
  const int budget_;
  uint64_t next_step_ = 0;
  uint64_t next_query_id_ = 1;
  std::map<uint64_t, IssuedQuery> issued_;                // every query id of the run
  std::map<uint64_t, teacher::Preference> stored_;        // every stored answer of the run
  std::vector<uint64_t> open_ids_;
  uint64_t open_step_ = 0;
  RoundRequest open_request_;
  std::deque<RoundRequest> queued_;                       // asynchronous requests behind the open one
  std::set<uint64_t> requested_steps_;                    // every step a round was requested at
  bool have_result_ = false;
  uint64_t result_step_ = 0;
  uint32_t model_version_ = 0;
  uint64_t model_step_ = 0;
  uint32_t labels_accepted_ = 0, labels_refused_ = 0, transitions_refused_ = 0, rounds_refused_ = 0;
  std::string last_refusal_;
};

}  // namespace surf
