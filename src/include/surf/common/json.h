// The two pieces every small JSON report needs (the reports are written by hand: a few flat fields each).
#pragma once

#include <cmath>
#include <sstream>
#include <string>

namespace surf {

// A finite number with 6 significant digits; NaN and infinities as null (JSON has neither).
inline std::string json_number(double x) {
  if (!std::isfinite(x)) return "null";
  std::ostringstream out;
  out.precision(6);
  out << x;
  return out.str();
}

// A quoted string with quotes, backslashes and control characters escaped.
inline std::string json_string(const std::string& s) {
  static const char* const hex = "0123456789abcdef";
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) < 0x20) {
      out += "\\u00";
      out += hex[(c >> 4) & 0xf];
      out += hex[c & 0xf];
      continue;
    }
    out += c;
  }
  return out + "\"";
}

}  // namespace surf
