// What the command-line tools of src/tools share: strict parsing of numeric flags and one exit-code convention
// (0 done, 1 error while working, 2 bad usage; the usage text follows a usage error).
#pragma once

#include <cstdio>
#include <exception>
#include <string>
#include <utility>

#include "surf/common/check.h"

namespace surf::cli {

// `text` as an int > 0, or std::invalid_argument naming the flag.
inline int positive_int(const std::string& flag, const std::string& text) {
  size_t used = 0;
  long value = 0;
  try {
    value = std::stol(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  require(used == text.size() && value > 0, str(flag, ": '", text, "' is not a positive integer"));
  return static_cast<int>(value);
}

// parse(argc, argv, help) -> Options, then run(options) -> exit code; --help prints `usage` (0), a parse error
// prints "<name>: <error>" and the usage (2), an error while running "<name>: error: <error>" (1).
template <class Parse, class Run>
int main_with_usage(const char* name, const char* usage, int argc, char** argv, Parse parse, Run run) {
  decltype(parse(argc, argv, std::declval<bool&>())) options;
  try {
    bool help = false;
    options = parse(argc, argv, help);
    if (help) {
      std::fputs(usage, stdout);
      return 0;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n%s", name, e.what(), usage);
    return 2;
  }
  try {
    return run(options);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: error: %s\n", name, e.what());
    return 1;
  }
}

}  // namespace surf::cli
