// The command line of a benchmark program, read one argument at a time: every argument must be --help / -h, a
// flag or option the program knows, and an option's value must be there and well formed. Anything else throws
// std::invalid_argument with a message naming the argument, so that bad input never silently becomes a
// default (std::atoi("abc") was 0 before, and --threads abc meant one thread).
#pragma once

#include <cstdint>
#include <cstdio>
#include <functional>
#include <stdexcept>
#include <string>

namespace surf::bench {

// `flag` is the option's name for the message, `text` its value.
inline int64_t parse_positive(const std::string& flag, const std::string& text) {
  size_t used = 0;
  long long value = 0;
  try {
    value = std::stoll(text, &used);
  } catch (const std::exception&) {  // not a number at all, or out of range
    used = 0;
  }
  if (used != text.size() || used == 0 || value <= 0)
    throw std::invalid_argument(flag + ": '" + text + "' is not a positive integer");
  return value;
}

class ArgReader {
 public:
  ArgReader(int argc, char** argv) : argc_(argc), argv_(argv) {}

  // Moves to the next argument; false after the last.
  bool next() {
    if (++i_ >= argc_) return false;
    arg_ = argv_[i_];
    return true;
  }
  const std::string& arg() const { return arg_; }
  bool is(const char* name) const { return arg_ == name; }
  bool is_help() const { return is("--help") || is("-h"); }

  // The option's value: the next argument.
  std::string value() {
    if (i_ + 1 >= argc_) throw std::invalid_argument(arg_ + " needs a value");
    return argv_[++i_];
  }
  int64_t positive() {
    const std::string flag = arg_;
    return parse_positive(flag, value());
  }
  [[noreturn]] void unknown() const {
    throw std::invalid_argument("unknown argument '" + arg_ + "' (see --help)");
  }

 private:
  int argc_;
  char** argv_;
  int i_ = 0;
  std::string arg_;
};

// The options every microbenchmark shares.
struct CommonOptions {
  std::string json_path;  // --json FILE: the figures as [{"name", "value", "unit"}, ...]
  bool quick = false;     // --quick: fewer repetitions
};

// Reads a microbenchmark's command line: --help / -h (prints `usage`), --json FILE, --quick, --threads N
// (when `set_threads` is given), and what `extra` accepts (it returns false for an argument it does not
// know). Returns -1 to go on, else the exit code: 0 after --help, 2 after a bad argument (its message on
// stderr).
inline int read_command_line(const char* program, int argc, char** argv, void (*usage)(),
                             CommonOptions& common, const std::function<void(int)>& set_threads = {},
                             const std::function<bool(ArgReader&)>& extra = {}) {
  try {
    for (ArgReader a(argc, argv); a.next();) {
      if (a.is_help()) {
        usage();
        return 0;
      } else if (a.is("--json")) {
        common.json_path = a.value();
      } else if (a.is("--quick")) {
        common.quick = true;
      } else if (set_threads && a.is("--threads")) {
        set_threads(int(a.positive()));
      } else if (!extra || !extra(a)) {
        a.unknown();
      }
    }
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "%s: %s\n", program, e.what());
    return 2;
  }
  return -1;
}

}  // namespace surf::bench
