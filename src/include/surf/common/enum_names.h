// One name table per enum: parsing, printing and the list of valid names in error messages all read the same
// table, so they cannot drift apart.
#pragma once

#include <array>
#include <stdexcept>
#include <string>
#include <utility>

namespace surf {

template <typename E, size_t N>
using EnumTable = std::array<std::pair<E, const char*>, N>;

// "a|b|c": the valid names, in table order.
template <typename E, size_t N>
std::string enum_names(const EnumTable<E, N>& table) {
  std::string out;
  for (const auto& [value, name] : table) out += (out.empty() ? "" : "|") + std::string(name);
  return out;
}

template <typename E, size_t N>
const char* enum_name(const EnumTable<E, N>& table, E value) {
  for (const auto& [v, name] : table)
    if (v == value) return name;
  return "?";
}

// The value named `text`; std::invalid_argument "unknown <what> '<text>' (a|b|c)" otherwise.
template <typename E, size_t N>
E parse_enum(const EnumTable<E, N>& table, const std::string& text, const char* what) {
  for (const auto& [value, name] : table)
    if (text == name) return value;
  throw std::invalid_argument("unknown " + std::string(what) + " '" + text + "' (" + enum_names(table) + ")");
}

}  // namespace surf
