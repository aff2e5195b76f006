// Private to the loop module: the byte-level pieces of the data log (surf/loop/run_data_log.h) that its writer
// and reader share, so the two cannot disagree on a field.
#pragma once

#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "surf/common/check.h"

namespace surf::data_log {

constexpr char kMagic[] = "SURFDLOG";  // 8 bytes in the file (no terminator)
constexpr uint32_t kStatesFlag = 1;
// A transition's flag byte.
constexpr uint8_t kSuccess = 1, kTimeLimit = 2, kDone = 4, kHasState = 8;
// A record's frame around its payload: kind + length before, the checksum after.
constexpr uint64_t kFrameBytes = 4 + 4 + 8;

template <typename T>
void put(std::string& out, const T& value) {
  static_assert(std::is_arithmetic_v<T>, "plain numbers only");
  out.append(reinterpret_cast<const char*>(&value), sizeof value);
}

inline void put_floats(std::string& out, const float* data, int64_t count) {
  out.append(reinterpret_cast<const char*>(data), size_t(count) * sizeof(float));
}

// Reads a payload field by field; running past its end throws naming `context` (file and offset).
class Cursor {
 public:
  Cursor(const std::string& bytes, size_t begin, size_t end, std::string context)
      : bytes_(bytes), at_(begin), end_(end), context_(std::move(context)) {}
  template <typename T>
  T get(const char* what) {
    T value;
    std::memcpy(&value, take(sizeof value, what), sizeof value);
    return value;
  }
  void floats(float* out, int64_t count, const char* what) {
    std::memcpy(out, take(size_t(count) * sizeof(float), what), size_t(count) * sizeof(float));
  }
  std::string text(size_t size, const char* what) { return std::string(take(size, what), size); }
  bool at_end() const { return at_ == end_; }
  [[noreturn]] void fail(const std::string& what) const { throw std::runtime_error(str(context_, ": ", what)); }

 private:
  const char* take(size_t size, const char* what) {
    if (size > end_ - at_) fail(str("the record ends inside its ", what));
    const char* p = bytes_.data() + at_;
    at_ += size;
    return p;
  }
  const std::string& bytes_;
  size_t at_, end_;
  std::string context_;
};

// The writer's and the reader's side of a field: `io(field, name)` appends it or reads it into place.
struct Out {
  std::string& payload;
  template <typename T>
  void operator()(const T& value, const char* /*name*/) {
    put(payload, value);
  }
};
struct In {
  Cursor& cursor;
  template <typename T>
  void operator()(T& value, const char* name) {
    value = cursor.get<T>(name);
  }
};

// The all-number records' fields in file order, one list for both sides (docs/datasets.md's table).
template <typename Io, typename Query>
void query_fields(Io&& io, Query& q) {
  io(q.id, "query id");
  io(q.round, "round");
  io(q.step, "step");
  io(q.origin.episode_first, "first episode");
  io(q.origin.start_first, "first start");
  io(q.origin.episode_second, "second episode");
  io(q.origin.start_second, "second start");
  io(q.length, "length");
  io(q.label_window_start, "label window start");
  io(q.label_window_steps, "label window steps");
}
template <typename Io, typename Model>
void model_fields(Io&& io, Model& m) {
  io(m.version, "version");
  io(m.round, "round");
  io(m.step, "step");
  io(m.bytes, "bytes");
  io(m.fnv1a, "fnv1a");
}

}  // namespace surf::data_log
