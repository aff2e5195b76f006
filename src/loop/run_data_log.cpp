// RunDataLogWriter: appends the records of surf/loop/run_data_log.h (the reader is run_data_log_read.cpp).
#include "surf/loop/run_data_log.h"

#include <cstring>
#include <filesystem>
#include <iterator>
#include <stdexcept>

#include "loop/experiment_state.h"
#include "loop/run_data_log_format.h"
#include "surf/common/check.h"
#include "surf/common/fnv1a.h"
#include "surf/reward/reward_ensemble.h"

namespace surf {
namespace fs = std::filesystem;
using data_log::put;

namespace {

std::string header(int obs_dim, int action_dim, bool states) {
  std::string h(data_log::kMagic, 8);
  put(h, kRunDataLogVersion);
  put(h, static_cast<uint32_t>(obs_dim));
  put(h, static_cast<uint32_t>(action_dim));
  put(h, static_cast<uint32_t>(states ? data_log::kStatesFlag : 0));
  return h;
}

}  // namespace

RunDataLogWriter::RunDataLogWriter(const std::string& path, int obs_dim, int action_dim, bool states)
    : path_(path), obs_dim_(obs_dim), action_dim_(action_dim), states_(states) {
  require(!fs::exists(path), str("data log ", path, " exists already"));
  out_.open(path, std::ios::binary);
  const std::string h = header(obs_dim, action_dim, states);
  out_.write(h.data(), std::streamsize(h.size()));
  out_.flush();
  require(out_.good(), str("cannot write the data log ", path));
}

RunDataLogWriter::RunDataLogWriter(const std::string& path, uint64_t length, int obs_dim, int action_dim)
    : path_(path), obs_dim_(obs_dim), action_dim_(action_dim) {
  require(fs::exists(path) && fs::file_size(path) >= length && length >= kRunDataLogHeaderBytes,
          str("cannot resume the data log ", path, ": it is missing or shorter (",
              fs::exists(path) ? fs::file_size(path) : 0, " bytes) than at the checkpoint (", length, " bytes)"));
  std::string h(kRunDataLogHeaderBytes, '\0');
  {
    std::ifstream in(path, std::ios::binary);
    in.read(h.data(), std::streamsize(h.size()));
  }
  // The header's flags decide whether states are logged: the run logs as it began.
  const bool with_states = h == header(obs_dim, action_dim, true);
  require(with_states || h == header(obs_dim, action_dim, false),
          str("cannot resume the data log ", path, ": its header is not version ", kRunDataLogVersion,
              " of a run with obs ", obs_dim, " / action ", action_dim,
              " (written by another version: resume with the commit in its config.yaml)"));
  states_ = with_states;
  fs::resize_file(path, length);  // records written after the checkpoint are redone
  out_.open(path, std::ios::binary | std::ios::app);
  require(out_.good(), str("cannot append to the data log ", path));
}

void RunDataLogWriter::append(DataRecordKind kind, const std::string& payload) {
  std::string frame;
  put(frame, static_cast<uint32_t>(kind));
  put(frame, static_cast<uint32_t>(payload.size()));
  const uint64_t sum = fnv1a(payload.data(), payload.size(), fnv1a(frame.data(), frame.size()));
  out_.write(frame.data(), std::streamsize(frame.size()));
  out_.write(payload.data(), std::streamsize(payload.size()));
  out_.write(reinterpret_cast<const char*>(&sum), sizeof sum);
  require(out_.good(), str("cannot write the data log ", path_));
}

void RunDataLogWriter::transition(const TransitionRecord& t) {
  require(t.obs && t.action && t.next_obs && t.obs->size() == obs_dim_ && t.next_obs->size() == obs_dim_ &&
              t.action->size() == action_dim_,
          str("data log: transition of step ", t.step, " has other dimensions than the log"));
  require(!states_ || t.state_before, str("data log: transition of step ", t.step, " carries no state"));
  std::string& p = payload_;
  p.clear();
  put(p, static_cast<int64_t>(t.step));
  put(p, static_cast<int32_t>(t.episode));
  put(p, static_cast<int32_t>(t.episode_step));
  data_log::put_floats(p, t.obs->data(), obs_dim_);
  data_log::put_floats(p, t.action->data(), action_dim_);
  data_log::put_floats(p, t.next_obs->data(), obs_dim_);
  put(p, t.true_reward);
  put(p, t.model_reward);
  const uint8_t flags = (t.success ? data_log::kSuccess : 0) | (t.time_limit ? data_log::kTimeLimit : 0) |
                        (t.done ? data_log::kDone : 0) | (states_ ? data_log::kHasState : 0);
  put(p, flags);
  if (states_) {
    nn::BinaryWriter state;  // the checkpoint's tagged SimState fields: states are rare and self-describing
    write_sim_state(state, *t.state_before);
    put(p, static_cast<uint32_t>(state.payload().size()));
    p += state.payload();
  }
  append(DataRecordKind::kTransition, p);
}

void RunDataLogWriter::query(const LoggedQuery& q) {
  std::string p;
  data_log::query_fields(data_log::Out{p}, q);
  append(DataRecordKind::kQuery, p);
}

void RunDataLogWriter::answer(const LoggedAnswer& a) {
  std::string p;
  put(p, a.id);
  put(p, a.round);
  put(p, static_cast<uint8_t>(a.choice));
  put(p, static_cast<uint32_t>(a.teacher.size()));
  p += a.teacher;
  append(DataRecordKind::kAnswer, p);
}

void RunDataLogWriter::model(const LoggedModel& m) {
  std::string p;
  data_log::model_fields(data_log::Out{p}, m);
  append(DataRecordKind::kModel, p);
}

uint64_t RunDataLogWriter::flush() {
  out_.flush();
  require(out_.good(), str("cannot write the data log ", path_));
  return fs::file_size(path_);
}

LoggedModel model_identity(const reward::RewardEnsemble& ensemble, const std::string& scratch) {
  ensemble.save(scratch);
  std::string bytes;
  {
    std::ifstream in(scratch, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  fs::remove(scratch);
  require(!bytes.empty(), str("data log: the reward model's checkpoint ", scratch, " is empty"));
  LoggedModel m;
  m.bytes = bytes.size();
  m.fnv1a = fnv1a(bytes.data(), bytes.size());
  return m;
}

}  // namespace surf
