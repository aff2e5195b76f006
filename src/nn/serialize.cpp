#include "surf/nn/serialize.h"

#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "surf/common/check.h"
#include "surf/common/fnv1a.h"

namespace surf::nn {
namespace {

constexpr char kMagic[8] = {'S', 'U', 'R', 'F', 'C', 'K', 'P', 'T'};
constexpr uint32_t kFormatVersion = 1;
// Sanity bound on a single field so a corrupt length cannot trigger a huge allocation.
constexpr uint64_t kMaxTagLength = 256;

uint64_t fnv1a(const std::string& data) { return surf::fnv1a(data.data(), data.size()); }

template <typename T>
void append(std::string& out, const T& value) {
  out.append(reinterpret_cast<const char*>(&value), sizeof(T));
}

}  // namespace

void BinaryWriter::tag(const std::string& name) {
  const uint32_t length = static_cast<uint32_t>(name.size());
  raw(&length, sizeof(length));
  raw(name.data(), name.size());
}

void BinaryWriter::u32(const std::string& name, uint32_t value) {
  tag(name);
  raw(&value, sizeof(value));
}
void BinaryWriter::u64(const std::string& name, uint64_t value) {
  tag(name);
  raw(&value, sizeof(value));
}
void BinaryWriter::i64(const std::string& name, int64_t value) {
  tag(name);
  raw(&value, sizeof(value));
}
void BinaryWriter::f32(const std::string& name, float value) {
  tag(name);
  raw(&value, sizeof(value));
}
void BinaryWriter::f64(const std::string& name, double value) {
  tag(name);
  raw(&value, sizeof(value));
}
void BinaryWriter::text(const std::string& name, const std::string& value) { bytes(name, value); }
void BinaryWriter::bytes(const std::string& name, const std::string& value) {
  tag(name);
  const uint64_t length = value.size();
  raw(&length, sizeof(length));
  raw(value.data(), value.size());
}
void BinaryWriter::floats(const std::string& name, const float* data, uint64_t count) {
  tag(name);
  raw(&count, sizeof(count));
  raw(data, count * sizeof(float));
}
void BinaryWriter::matrix(const std::string& name, const Matrix& value) {
  tag(name);
  const int64_t rows = value.rows(), cols = value.cols();
  raw(&rows, sizeof(rows));
  raw(&cols, sizeof(cols));
  raw(value.data(), static_cast<size_t>(value.size()) * sizeof(float));
}

void BinaryWriter::save(const std::string& path, const std::string& kind, uint32_t kind_version) const {
  std::string header(kMagic, sizeof(kMagic));
  append(header, kFormatVersion);
  append(header, static_cast<uint32_t>(kind.size()));
  header += kind;
  append(header, kind_version);
  append(header, static_cast<uint64_t>(payload_.size()));
  append(header, fnv1a(payload_));
  const std::string temporary = path + ".tmp";
  {
    std::ofstream file(temporary, std::ios::binary | std::ios::trunc);
    if (!file) throw std::runtime_error(str("cannot open '", temporary, "' for writing"));
    file.write(header.data(), static_cast<std::streamsize>(header.size()));
    file.write(payload_.data(), static_cast<std::streamsize>(payload_.size()));
    file.flush();
    if (!file) throw std::runtime_error(str("write to '", temporary, "' failed (disk full?)"));
  }
  if (std::rename(temporary.c_str(), path.c_str()) != 0) {
    std::remove(temporary.c_str());
    throw std::runtime_error(str("cannot rename '", temporary, "' to '", path, "'"));
  }
}

BinaryReader::BinaryReader(std::string payload, std::string context)
    : payload_(std::move(payload)), context_(std::move(context)) {}

BinaryReader::BinaryReader(const std::string& path, const std::string& expected_kind,
                           uint32_t max_kind_version)
    : context_("'" + path + "'") {
  std::ifstream file(path, std::ios::binary);
  if (!file) throw std::runtime_error(str("cannot open checkpoint '", path, "' (missing or unreadable)"));
  std::stringstream buffer;
  buffer << file.rdbuf();
  std::string data = buffer.str();
  size_t at = 0;
  auto take = [&](void* out, size_t size, const char* what) {
    if (data.size() - at < size) fail(str("truncated header (", what, ")"));
    std::memcpy(out, data.data() + at, size);
    at += size;
  };
  char magic[sizeof(kMagic)];
  if (data.size() < sizeof(kMagic) || std::memcmp(data.data(), kMagic, sizeof(kMagic)) != 0) {
    fail("not a SURF checkpoint (bad magic)");
  }
  take(magic, sizeof(magic), "magic");
  uint32_t format_version = 0, kind_length = 0;
  take(&format_version, sizeof(format_version), "format version");
  if (format_version != kFormatVersion) {
    fail(str("unsupported checkpoint format version ", format_version, " (this build reads ", kFormatVersion,
             ")"));
  }
  take(&kind_length, sizeof(kind_length), "kind");
  if (kind_length > kMaxTagLength) fail("corrupt header (kind length)");
  std::string kind(kind_length, '\0');
  take(kind.data(), kind_length, "kind");
  if (kind != expected_kind) fail(str("holds a '", kind, "' checkpoint, expected '", expected_kind, "'"));
  take(&kind_version_, sizeof(kind_version_), "kind version");
  if (kind_version_ < 1 || kind_version_ > max_kind_version) {
    fail(str("'", kind, "' version ", kind_version_, " is not supported (this build reads up to ",
             max_kind_version, ")"));
  }
  uint64_t length = 0, checksum = 0;
  take(&length, sizeof(length), "payload length");
  take(&checksum, sizeof(checksum), "checksum");
  if (data.size() - at != length) {
    fail(str("payload is ", data.size() - at, " bytes, header says ", length, " (truncated or padded file)"));
  }
  payload_ = data.substr(at);
  if (fnv1a(payload_) != checksum) fail("checksum mismatch (corrupt file)");
}

void BinaryReader::fail(const std::string& message) const {
  throw std::runtime_error(str("checkpoint ", context_, ": ", message));
}

void BinaryReader::raw(void* data, size_t size, const std::string& what) {
  if (payload_.size() - offset_ < size) fail(str("truncated while reading '", what, "'"));
  std::memcpy(data, payload_.data() + offset_, size);
  offset_ += size;
}

void BinaryReader::expect_tag(const std::string& name) {
  uint32_t length = 0;
  raw(&length, sizeof(length), name);
  if (length > kMaxTagLength) fail(str("corrupt field header where '", name, "' was expected"));
  std::string found(length, '\0');
  raw(found.data(), length, name);
  if (found != name) fail(str("expected field '", name, "', found '", found, "'"));
}

uint32_t BinaryReader::u32(const std::string& name) {
  expect_tag(name);
  uint32_t value;
  raw(&value, sizeof(value), name);
  return value;
}
uint64_t BinaryReader::u64(const std::string& name) {
  expect_tag(name);
  uint64_t value;
  raw(&value, sizeof(value), name);
  return value;
}
int64_t BinaryReader::i64(const std::string& name) {
  expect_tag(name);
  int64_t value;
  raw(&value, sizeof(value), name);
  return value;
}
float BinaryReader::f32(const std::string& name) {
  expect_tag(name);
  float value;
  raw(&value, sizeof(value), name);
  return value;
}
double BinaryReader::f64(const std::string& name) {
  expect_tag(name);
  double value;
  raw(&value, sizeof(value), name);
  return value;
}
std::string BinaryReader::text(const std::string& name) { return bytes(name); }
std::string BinaryReader::bytes(const std::string& name) {
  expect_tag(name);
  uint64_t length = 0;
  raw(&length, sizeof(length), name);
  if (length > payload_.size() - offset_) fail(str("truncated while reading '", name, "'"));
  std::string value(payload_.data() + offset_, length);
  offset_ += length;
  return value;
}
void BinaryReader::floats(const std::string& name, float* data, uint64_t count) {
  expect_tag(name);
  uint64_t stored = 0;
  raw(&stored, sizeof(stored), name);
  if (stored != count) fail(str("field '", name, "' holds ", stored, " values, expected ", count));
  if (count > (payload_.size() - offset_) / sizeof(float)) fail(str("truncated while reading '", name, "'"));
  raw(data, count * sizeof(float), name);
}
std::vector<float> BinaryReader::floats(const std::string& name) {
  expect_tag(name);
  uint64_t count = 0;
  raw(&count, sizeof(count), name);
  if (count > (payload_.size() - offset_) / sizeof(float)) fail(str("truncated while reading '", name, "'"));
  std::vector<float> values(count);
  raw(values.data(), count * sizeof(float), name);
  return values;
}
void BinaryReader::matrix(const std::string& name, Matrix& value, int64_t rows, int64_t cols) {
  expect_tag(name);
  int64_t stored_rows = 0, stored_cols = 0;
  raw(&stored_rows, sizeof(stored_rows), name);
  raw(&stored_cols, sizeof(stored_cols), name);
  if (stored_rows != rows || stored_cols != cols) {
    fail(str("field '", name, "' is ", stored_rows, "x", stored_cols, ", expected ", rows, "x", cols));
  }
  value.resize(rows, cols);
  raw(value.data(), static_cast<size_t>(rows * cols) * sizeof(float), name);
}
Matrix BinaryReader::matrix(const std::string& name) {
  const size_t start = offset_;
  expect_tag(name);
  int64_t rows = 0, cols = 0;
  raw(&rows, sizeof(rows), name);
  raw(&cols, sizeof(cols), name);
  if (rows < 0 || cols < 0 ||
      (cols > 0 && static_cast<uint64_t>(rows) > (payload_.size() - offset_) / sizeof(float) / cols)) {
    fail(str("field '", name, "' has an impossible shape ", rows, "x", cols));
  }
  offset_ = start;
  Matrix value;
  matrix(name, value, rows, cols);
  return value;
}

void BinaryReader::expect_end() const {
  if (!at_end()) fail(str(payload_.size() - offset_, " unexpected trailing bytes"));
}

}  // namespace surf::nn
