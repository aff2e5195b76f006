#include "surf/loop/learner_session.h"

#include <algorithm>
#include <stdexcept>

#include <Eigen/Core>

#include "surf/common/check.h"

namespace surf {

LearnerSession::LearnerSession(PreferenceLearner& learner, int budget) : learner_(learner), budget_(budget) {}

std::string LearnerSession::check_steps(const std::vector<uint64_t>& steps, size_t* already_held) const {
  size_t first = 0;
  while (first < steps.size() && steps[first] < next_step_) ++first;
  for (size_t i = first; i < steps.size(); ++i) {
    const uint64_t expected = next_step_ + (i - first);
    if (steps[i] != expected)
      return str("transition of step ", steps[i], " where step ", expected, " was expected (a gap or a reordering)");
  }
  *already_held = first;
  return "";
}

void LearnerSession::store_step(const float* obs, const float* action, float true_reward, bool done) {
  const Eigen::Map<const Eigen::VectorXf> o(obs, learner_.episodes().obs_dim()),
      a(action, learner_.episodes().action_dim());
  learner_.add_step(o, a, true_reward, done);
  ++next_step_;
}

RoundDecision LearnerSession::decide(const RoundRequest& r, std::string* reason) const {
  if (r.wait && have_result_ && r.step == result_step_ && !round_open()) return RoundDecision::kAnswerLast;
  const bool known = requested_steps_.count(r.step) > 0;
  if (!r.wait && known) return RoundDecision::kAcknowledge;
  auto refuse = [&](std::string why) {
    *reason = std::move(why);
    return RoundDecision::kRefuse;
  };
  if (r.wait && !queued_.empty())
    return refuse("asynchronous rounds are still queued: a synchronous round cannot overtake them");
  if (r.wait && round_open() && r.step != open_step_)
    return refuse(str("round ", learner_.rounds(), " asked at step ", open_step_, " is still open"));
  if (known) return RoundDecision::kWait;  // synchronous: the open round asked at this step
  if (r.step != next_step_)
    return refuse(str("asked at step ", r.step, " but the learner has transitions up to step ", next_step_,
                      " (send them first)"));
  if (r.max_queries <= 0 || r.max_queries > budget_left())
    return refuse(str(r.max_queries, " queries asked, ", budget_left(), " left in the budget"));
  // A request that cannot open (e.g. no complete episode yet) is refused before anyone records it.
  if (!round_open())
    if (std::string why = learner_.round_refusal(r.max_queries); !why.empty()) return refuse(why);
  return RoundDecision::kOpen;
}

std::string LearnerSession::request_round(const RoundRequest& r, bool* opened) {
  requested_steps_.insert(r.step);
  *opened = false;
  if (round_open()) {  // asynchronous: it opens when the open one is complete
    queued_.push_back(r);
    return "";
  }
  const std::string error = open_round(r);
  *opened = error.empty();
  return error;
}

std::string LearnerSession::open_round(const RoundRequest& r) {
  try {
    const reward::SegmentPairs& pairs = learner_.begin_round(r.max_queries);
    open_step_ = r.step;
    open_request_ = r;
    open_ids_.clear();
    const uint32_t round = static_cast<uint32_t>(learner_.rounds());
    for (int i = 0; i < pairs.size(); ++i) {
      const uint64_t id = next_query_id_++;
      issued_[id] = IssuedQuery{round, i};
      open_ids_.push_back(id);
    }
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

int LearnerSession::budget_left() const {
  int asked = learner_.total_feedback() + (round_open() ? int(open_ids_.size()) : 0);
  for (const auto& q : queued_) asked += q.max_queries;
  return budget_ - asked;
}

int LearnerSession::answered() const {
  return static_cast<int>(std::count_if(open_ids_.begin(), open_ids_.end(), [&](uint64_t id) { return stored(id); }));
}

bool LearnerSession::all_answered() const {
  return round_open() && std::all_of(open_ids_.begin(), open_ids_.end(), [&](uint64_t id) { return stored(id); });
}

const IssuedQuery* LearnerSession::issued(uint64_t query_id) const {
  const auto it = issued_.find(query_id);
  return it == issued_.end() ? nullptr : &it->second;
}

std::string LearnerSession::check_label(uint64_t query_id, uint32_t round, teacher::Preference choice) const {
  const IssuedQuery* q = issued(query_id);
  if (!q) return str("unknown query id ", query_id);
  if (round != q->round) return str("query ", query_id, " belongs to round ", q->round, ", not ", round);
  const auto stored_answer = stored_.find(query_id);
  if (stored_answer != stored_.end()) {
    if (stored_answer->second == choice) return "";  // a resend: acknowledged again
    return str("query ", query_id, " already has a different stored answer (", teacher::to_string(stored_answer->second),
               ")");
  }
  if (!round_open() || int(q->round) != learner_.rounds())
    return str("round ", q->round, " of query ", query_id, " is closed");
  return "";
}

bool LearnerSession::accept_label(uint64_t query_id, teacher::Preference choice) {
  ++labels_accepted_;
  return stored_.emplace(query_id, choice).second;
}

FeedbackRoundStats LearnerSession::complete_round() {
  require(all_answered(), "complete_round: the open round has unanswered queries");
  std::vector<teacher::Preference> answers;
  for (uint64_t id : open_ids_) answers.push_back(stored_.at(id));
  const FeedbackRoundStats stats = learner_.complete_round(answers);
  model_step_ = open_step_;
  ++model_version_;
  have_result_ = true;
  result_step_ = open_step_;
  open_ids_.clear();
  return stats;
}

std::string LearnerSession::open_queued() {
  if (queued_.empty() || round_open()) return "";
  const RoundRequest next = queued_.front();
  queued_.pop_front();
  return open_round(next);
}

void LearnerSession::refuse(const std::string& reason, Refused what) {
  (what == Refused::kLabel ? labels_refused_ : what == Refused::kTransitions ? transitions_refused_ : rounds_refused_) += 1;
  last_refusal_ = reason;
}

uint32_t LearnerSession::refused(Refused what) const {
  return what == Refused::kLabel ? labels_refused_ : what == Refused::kTransitions ? transitions_refused_ : rounds_refused_;
}

}  // namespace surf
