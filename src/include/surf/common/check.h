// Argument checks that throw with a readable message: bad input is an error, never undefined behaviour.
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>

namespace surf {

// Throws std::invalid_argument(message) when `condition` is false.
inline void require(bool condition, const std::string& message) {
  if (!condition) throw std::invalid_argument(message);
}

// Concatenates any streamable values into one string: require(n > 0, str("n must be > 0, got ", n)).
template <typename... Parts>
std::string str(const Parts&... parts) {
  std::ostringstream out;
  (out << ... << parts);
  return out.str();
}

}  // namespace surf
