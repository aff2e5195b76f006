#include "surf/loop/pixel_query_book.h"

#include <stdexcept>

#include "surf/common/check.h"
#include "surf/loop/pixel_labeller.h"

namespace surf {

void PixelQueryBook::open(uint32_t round, uint64_t first_id, int count) {
  if (open_) throw std::logic_error(str("pixel queries: session ", round, " opened while ", round_, " is open"));
  require(count >= 0, "pixel queries: negative count");
  std::vector<uint64_t> ids;
  for (int i = 0; i < count; ++i) {
    const uint64_t id = first_id + static_cast<uint64_t>(i);
    if (issued_.count(id)) throw std::logic_error(str("pixel queries: query id ", id, " issued twice"));
    ids.push_back(id);
  }
  for (uint64_t id : ids) issued_[id] = round;
  open_ids_ = std::move(ids);
  round_ = round;
  open_ = true;
}

std::string PixelQueryBook::check(uint64_t query_id, uint32_t round, teacher::Preference choice) const {
  const auto q = issued_.find(query_id);
  if (q == issued_.end()) return str("unknown query id ", query_id);
  if (round != q->second) return str("query ", query_id, " belongs to round ", q->second, ", not ", round);
  const auto stored = stored_.find(query_id);
  if (stored != stored_.end()) {
    if (stored->second == choice) return "";  // a resend after a lost answer: acknowledged again
    return str("query ", query_id, " already has a different stored answer (", teacher::to_string(stored->second),
               ")");
  }
  // (An id without a stored answer is of the open session: close() needs every answer, unlike reward_node's
  // asynchronous rounds, so "a closed round" cannot arise here.)
  return "";
}

bool PixelQueryBook::accept(uint64_t query_id, teacher::Preference choice) {
  ++accepted_;
  return stored_.emplace(query_id, choice).second;
}

int PixelQueryBook::answered() const {
  int n = 0;
  for (uint64_t id : open_ids_) n += stored_.count(id) ? 1 : 0;
  return n;
}

std::vector<int> PixelQueryBook::close() {
  if (!open_) throw std::logic_error("pixel queries: close() without an open session");
  if (pending() > 0) throw std::logic_error(str("pixel queries: session ", round_, " has ", pending(), " unanswered"));
  std::vector<int> labels;
  for (uint64_t id : open_ids_) {
    switch (stored_.at(id)) {
      case teacher::Preference::kFirst: labels.push_back(0); break;
      case teacher::Preference::kSecond: labels.push_back(1); break;
      default: labels.push_back(kPixelNoLabel); break;  // SKIP, and EQUAL: no hard label to train on
    }
  }
  open_ = false;
  open_ids_.clear();
  return labels;
}

void PixelQueryBook::refuse(const std::string& reason) {
  ++refused_;
  last_refusal_ = reason;
}

}  // namespace surf
