// Seeded file damage for the corruption tests: one byte XOR-ed with a random non-zero value, or the file cut
// at a random length (a crash during a copy, a full disk).
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "surf/common/rng.h"

namespace surf::test {

inline std::string read_file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

inline void write_file_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

struct Mutation {
  bool truncate = false;
  size_t offset = 0;  // the byte flipped, or the new length
  uint8_t mask = 0;
  std::string describe() const {
    return truncate ? "truncated to " + std::to_string(offset) + " bytes"
                    : "byte " + std::to_string(offset) + " ^= " + std::to_string(int(mask));
  }
};

// Every third mutation is a truncation; flips favour the first 64 bytes (the header) one time in four.
inline Mutation random_mutation(size_t size, Rng& rng) {
  Mutation m;
  m.truncate = rng.integer(0, 2) == 0;
  if (m.truncate) {
    m.offset = static_cast<size_t>(rng.integer(0, static_cast<int64_t>(size) - 1));
  } else {
    const bool header = rng.integer(0, 3) == 0 && size > 64;
    m.offset = static_cast<size_t>(rng.integer(0, static_cast<int64_t>(header ? 63 : size - 1)));
    m.mask = static_cast<uint8_t>(rng.integer(1, 255));
  }
  return m;
}

inline std::string apply_mutation(std::string bytes, const Mutation& m) {
  if (m.truncate) {
    bytes.resize(m.offset);
  } else {
    bytes[m.offset] = static_cast<char>(static_cast<uint8_t>(bytes[m.offset]) ^ m.mask);
  }
  return bytes;
}

}  // namespace surf::test
