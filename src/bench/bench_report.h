// What every benchmark prints and writes: figures as {name, value, unit} records, the JSON list of them that
// `scripts/bench <name> --json FILE` promises, and the machine's load (figures on a shared machine need it).
#pragma once

#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace surf::bench {

struct Record {
  std::string name;
  double value;
  std::string unit;
};

// Writes `records` as a JSON list of {"name", "value", "unit"}; throws std::runtime_error if the file cannot be written.
inline void write_json(const std::string& path, const std::vector<Record>& records) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error("cannot write '" + path + "'");
  out << "[\n";
  for (size_t i = 0; i < records.size(); ++i) {
    char value[64];
    std::snprintf(value, sizeof(value), "%.6g", records[i].value);
    out << "  {\"name\": \"" << records[i].name << "\", \"value\": " << value << ", \"unit\": \""
        << records[i].unit << "\"}" << (i + 1 < records.size() ? "," : "") << "\n";
  }
  out << "]\n";
  if (!out) throw std::runtime_error("cannot write '" + path + "'");
}

// The 1-minute load average, as /proc/loadavg shows it ("?" when unreadable).
inline std::string load_average() {
  std::ifstream f("/proc/loadavg");
  std::string one;
  f >> one;
  return one.empty() ? "?" : one;
}

}  // namespace surf::bench
