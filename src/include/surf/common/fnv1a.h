// FNV-1a, 64 bit: the checksum of checkpoint payloads and the content fingerprint of data sets. Streaming: pass
// the previous result as `hash` to continue over several buffers.
#pragma once

#include <cstddef>
#include <cstdint>

namespace surf {

constexpr uint64_t kFnv1aOffset = 1469598103934665603ull;

inline uint64_t fnv1a(const void* data, size_t size, uint64_t hash = kFnv1aOffset) {
  const auto* bytes = static_cast<const unsigned char*>(data);
  for (size_t i = 0; i < size; ++i) {
    hash ^= bytes[i];
    hash *= 1099511628211ull;
  }
  return hash;
}

}  // namespace surf
