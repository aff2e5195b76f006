// The label protocol of a pixel run whose queries a teacher outside the agent answers (docs/pixels.md, "Human
// and outside teachers"): which query ids were issued in which session, which answers are stored, and the rules
// reward_node's LearnerSession applies to labels, so teachers see one behaviour for state and pixel runs.
// ROS-free: agent_node's PixelLabelExchange translates messages into these calls.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "surf/teacher/preference.h"

namespace surf {

class PixelQueryBook {
 public:
  // Opens session `round` with `count` queries whose ids are first_id, first_id + 1, ... . The caller passes
  // 1 + the queries asked before the session, so ids are unique within the run and the same after a resume.
  // Throws std::logic_error while a session is open or for an id already issued.
  void open(uint32_t round, uint64_t first_id, int count);
  bool is_open() const { return open_; }
  uint32_t round() const { return round_; }
  const std::vector<uint64_t>& open_ids() const { return open_ids_; }

  // "" when the answer can be stored (or is a resend of the stored one), else why not: an unknown query id (also
  // one of a session before this process started), a round that is not the query's, a different answer to a
  // stored one.
  std::string check(uint64_t query_id, uint32_t round, teacher::Preference choice) const;
  // Stores a checked answer; true when it is new (a resend is acknowledged but changes nothing).
  bool accept(uint64_t query_id, teacher::Preference choice);
  int answered() const;  // open queries with a stored answer
  int pending() const { return static_cast<int>(open_ids_.size()) - answered(); }

  // Closes the session and returns its labels in id order: 0 FIRST, 1 SECOND, -1 (no label) for SKIP and
  // EQUAL (the pixel loss has hard labels only). Throws std::logic_error while answers are missing.
  std::vector<int> close();

  void refuse(const std::string& reason);
  uint32_t accepted_count() const { return accepted_; }  // resends included, as reward_node counts them
  uint32_t refused_count() const { return refused_; }
  const std::string& last_refusal() const { return last_refusal_; }

 private:
  bool open_ = false;
  uint32_t round_ = 0;
  std::vector<uint64_t> open_ids_;
  std::map<uint64_t, uint32_t> issued_;                // every id of this process's sessions -> its session
  std::map<uint64_t, teacher::Preference> stored_;     // every stored answer
  uint32_t accepted_ = 0, refused_ = 0;
  std::string last_refusal_;
};

}  // namespace surf
