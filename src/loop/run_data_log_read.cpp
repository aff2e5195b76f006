// read_run_data_log: the records of surf/loop/run_data_log.h back, every frame, checksum and field checked.
#include <cmath>
#include <fstream>
#include <iterator>
#include <stdexcept>

#include "loop/experiment_state.h"
#include "loop/run_data_log_format.h"
#include "surf/common/check.h"
#include "surf/common/fnv1a.h"
#include "surf/loop/run_data_log.h"

namespace surf {
namespace {

using data_log::Cursor;

LoggedTransition read_transition(Cursor& c, const RunDataLog& log, bool keep_states, const std::string& context) {
  LoggedTransition t;
  t.step = c.get<int64_t>("step");
  t.episode = c.get<int32_t>("episode");
  t.episode_step = c.get<int32_t>("episode step");
  t.obs.resize(size_t(log.obs_dim));
  t.action.resize(size_t(log.action_dim));
  t.next_obs.resize(size_t(log.obs_dim));
  c.floats(t.obs.data(), log.obs_dim, "obs");
  c.floats(t.action.data(), log.action_dim, "action");
  c.floats(t.next_obs.data(), log.obs_dim, "next_obs");
  t.true_reward = c.get<double>("true reward");
  t.model_reward = c.get<float>("model reward");
  const auto flags = c.get<uint8_t>("flags");
  if (flags & ~(data_log::kSuccess | data_log::kTimeLimit | data_log::kDone | data_log::kHasState))
    c.fail(str("transition of step ", t.step, ": undefined flags ", int(flags)));
  t.success = flags & data_log::kSuccess;
  t.time_limit = flags & data_log::kTimeLimit;
  t.done = flags & data_log::kDone;
  t.has_state = flags & data_log::kHasState;
  if (t.has_state != log.states)
    c.fail(str("transition of step ", t.step, t.has_state ? " carries a state" : " carries no state",
               ", the header says otherwise"));
  if (t.has_state) {
    const auto size = c.get<uint32_t>("state length");
    nn::BinaryReader in(c.text(size, "state"), context);
    SimState state = read_sim_state(in, context);
    in.expect_end();
    if (keep_states) t.state = std::move(state);
  }
  if (t.step < 0 || t.episode < 0 || t.episode_step < 0 || (t.time_limit && !t.done))
    c.fail(str("transition of step ", t.step, ": inconsistent step, episode or end flags"));
  return t;
}

LoggedQuery read_query(Cursor& c) {
  LoggedQuery q;
  data_log::query_fields(data_log::In{c}, q);
  if (q.origin.episode_first < 0 || q.origin.start_first < 0 || q.origin.episode_second < 0 ||
      q.origin.start_second < 0 || q.length == 0 ||
      uint64_t(q.label_window_start) + q.label_window_steps > q.length)
    c.fail(str("query ", q.id, ": negative origin or a label window outside its ", q.length, "-step segments"));
  return q;
}

LoggedAnswer read_answer(Cursor& c) {
  LoggedAnswer a;
  a.id = c.get<uint64_t>("query id");
  a.round = c.get<uint32_t>("round");
  const auto choice = c.get<uint8_t>("choice");
  if (choice > static_cast<uint8_t>(teacher::Preference::kSkip))
    c.fail(str("answer to query ", a.id, ": undefined choice ", int(choice)));
  a.choice = static_cast<teacher::Preference>(choice);
  a.teacher = c.text(c.get<uint32_t>("teacher length"), "teacher");
  return a;
}

LoggedModel read_model(Cursor& c) {
  LoggedModel m;
  data_log::model_fields(data_log::In{c}, m);
  return m;
}

}  // namespace

RunDataLog read_run_data_log(const std::string& path, bool keep_states) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(str("data log ", path, ": cannot open it"));
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  Cursor head(bytes, 0, bytes.size(), str("data log ", path));
  if (bytes.size() < kRunDataLogHeaderBytes || bytes.compare(0, 8, data_log::kMagic, 8) != 0)
    head.fail("not a surf-ros run data log (no SURFDLOG header)");
  head.text(8, "magic");
  const auto version = head.get<uint32_t>("version");
  if (version != kRunDataLogVersion)
    head.fail(str("version ", version, "; this build reads version ", kRunDataLogVersion,
                  ": read it with the build in its config.yaml's commit"));
  RunDataLog log;
  log.obs_dim = int(head.get<uint32_t>("obs_dim"));
  log.action_dim = int(head.get<uint32_t>("action_dim"));
  const auto flags = head.get<uint32_t>("flags");
  if ((flags & ~data_log::kStatesFlag) || log.obs_dim <= 0 || log.action_dim <= 0)
    head.fail(str("bad header (obs_dim ", log.obs_dim, ", action_dim ", log.action_dim, ", flags ", flags, ")"));
  log.states = flags & data_log::kStatesFlag;

  size_t at = kRunDataLogHeaderBytes;
  while (at < bytes.size()) {
    const std::string context = str("data log ", path, ", record at byte ", at);
    Cursor frame(bytes, at, bytes.size(), context);
    if (bytes.size() - at < data_log::kFrameBytes)
      frame.fail(str("torn last record (", bytes.size() - at, " bytes; an interrupted write): resume the run "
                     "with surf_run --resume, which cuts the log back to its checkpoint"));
    const auto kind = frame.get<uint32_t>("kind");
    const auto size = frame.get<uint32_t>("length");
    if (size > bytes.size() - at - data_log::kFrameBytes)
      frame.fail(str("torn last record (", size, " payload bytes announced, ", bytes.size() - at - 16,
                     " left; an interrupted write): resume the run with surf_run --resume, which cuts the log "
                     "back to its checkpoint"));
    const size_t payload = at + 8;
    uint64_t stored;
    std::memcpy(&stored, bytes.data() + payload + size, sizeof stored);
    if (stored != fnv1a(bytes.data() + at, 8 + size_t(size)))
      frame.fail("checksum mismatch (the file is damaged)");
    Cursor c(bytes, payload, payload + size, context);
    switch (static_cast<DataRecordKind>(kind)) {
      case DataRecordKind::kTransition: log.transitions.push_back(read_transition(c, log, keep_states, context)); break;
      case DataRecordKind::kQuery: log.queries.push_back(read_query(c)); break;
      case DataRecordKind::kAnswer: log.answers.push_back(read_answer(c)); break;
      case DataRecordKind::kModel: log.models.push_back(read_model(c)); break;
      default: c.fail(str("unknown record kind ", kind));
    }
    if (!c.at_end()) c.fail(str("record of kind ", kind, " has unread bytes"));
    at = payload + size + 8;
    ++log.records;
  }
  return log;
}

}  // namespace surf
