// Versioned binary checkpoint format shared by nets, optimisers, the SAC agent and the replay buffer.
//
// File layout: magic "SURFCKPT", format version (u32), kind tag (length-prefixed string, e.g. "mlp", "sac"),
// kind version (u32), payload length (u64), payload FNV-1a 64 checksum (u64), payload. The payload is a
// sequence of tagged fields written by BinaryWriter; BinaryReader checks every tag, size and bound, so a
// corrupt, truncated or mismatched file raises std::runtime_error naming the problem instead of crashing or
// loading garbage.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "surf/nn/tensor.h"

namespace surf::nn {

class BinaryWriter {
 public:
  void u32(const std::string& tag, uint32_t value);
  void u64(const std::string& tag, uint64_t value);
  void i64(const std::string& tag, int64_t value);
  void f32(const std::string& tag, float value);
  void f64(const std::string& tag, double value);
  void text(const std::string& tag, const std::string& value);
  void floats(const std::string& tag, const float* data, uint64_t count);
  void matrix(const std::string& tag, const Matrix& value);
  void bytes(const std::string& tag, const std::string& value);
  const std::string& payload() const { return payload_; }

  // Writes the framed file atomically (temporary file + rename). Throws std::runtime_error on I/O failure.
  void save(const std::string& path, const std::string& kind, uint32_t kind_version) const;

 private:
  void raw(const void* data, size_t size) { payload_.append(static_cast<const char*>(data), size); }
  void tag(const std::string& name);
  std::string payload_;
};

class BinaryReader {
 public:
  // Reads and verifies a framed file: magic, format version, kind == expected_kind, kind version in
  // [1, max_kind_version], length and checksum. The kind version found is kind_version().
  BinaryReader(const std::string& path, const std::string& expected_kind, uint32_t max_kind_version);
  // Parses an in-memory payload (for nesting). `context` names the source in error messages.
  BinaryReader(std::string payload, std::string context);

  uint32_t kind_version() const { return kind_version_; }
  uint32_t u32(const std::string& tag);
  uint64_t u64(const std::string& tag);
  int64_t i64(const std::string& tag);
  float f32(const std::string& tag);
  double f64(const std::string& tag);
  std::string text(const std::string& tag);
  // Reads exactly `count` floats (a different stored count is an error).
  void floats(const std::string& tag, float* data, uint64_t count);
  std::vector<float> floats(const std::string& tag);
  // Reads a matrix that must have exactly rows x cols (mismatch -> error naming the tag and both shapes).
  void matrix(const std::string& tag, Matrix& value, int64_t rows, int64_t cols);
  Matrix matrix(const std::string& tag);
  std::string bytes(const std::string& tag);
  bool at_end() const { return offset_ == payload_.size(); }
  // Throws if unread bytes remain (a file written by something else).
  void expect_end() const;

 private:
  void raw(void* data, size_t size, const std::string& what);
  void expect_tag(const std::string& name);
  [[noreturn]] void fail(const std::string& message) const;
  std::string payload_;
  std::string context_;
  size_t offset_ = 0;
  uint32_t kind_version_ = 0;
};

}  // namespace surf::nn
