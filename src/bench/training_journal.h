// A benchmark's record of finished trainings, one tab-separated line each, so that an interrupted multi-hour
// run can be resumed: a job found in the journal is not trained again. Every line carries the settings that
// change a training's result (its "fingerprint"); a journal written with other settings is refused rather than
// mixed in. Lines are appended and flushed as each training ends: a run killed mid-training loses only that one.
#pragma once

#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace surf::bench {

struct JournalEntry {
  double accuracy = 0.0;
  double seconds = 0.0;
};

class TrainingJournal {
 public:
  // Reads `path` if it exists (every line must carry `fingerprint`); later appends go to the same file.
  TrainingJournal(std::string path, std::string fingerprint)
      : path_(std::move(path)), fingerprint_(std::move(fingerprint)) {
    if (fingerprint_.find('\t') != std::string::npos || fingerprint_.find('\n') != std::string::npos)
      throw std::invalid_argument("journal fingerprint must not contain tabs or newlines");
    std::ifstream in(path_);
    if (!in) return;
    std::string line;
    int number = 0;
    while (std::getline(in, line)) {
      ++number;
      if (line.empty() || line[0] == '#') continue;
      std::vector<std::string> fields;
      std::stringstream ss(line);
      std::string field;
      while (std::getline(ss, field, '\t')) fields.push_back(field);
      const std::string where = path_ + ":" + std::to_string(number);
      if (fields.size() != 4)
        throw std::runtime_error(where + ": expected 4 tab-separated fields (key, accuracy, seconds, settings)");
      if (fields[3] != fingerprint_)
        throw std::runtime_error(where + ": written with other settings ('" + fields[3] + "', this run: '" +
                                 fingerprint_ + "'); give another journal file");
      JournalEntry e;
      try {
        size_t used_a = 0, used_s = 0;
        e.accuracy = std::stod(fields[1], &used_a);
        e.seconds = std::stod(fields[2], &used_s);
        if (used_a != fields[1].size() || used_s != fields[2].size()) throw std::invalid_argument("trailing");
      } catch (const std::exception&) {
        throw std::runtime_error(where + ": accuracy and seconds must be numbers");
      }
      entries_[fields[0]] = e;  // a repeated key (two runs appending at once): the later line wins
    }
  }

  const std::string& path() const { return path_; }
  size_t size() const { return entries_.size(); }

  // The recorded result of `key`, or nullptr.
  const JournalEntry* find(const std::string& key) const {
    const auto it = entries_.find(key);
    return it == entries_.end() ? nullptr : &it->second;
  }

  // Records `key` in memory and appends it to the file (flushed); throws if the file cannot be written.
  void add(const std::string& key, const JournalEntry& e) {
    if (key.find('\t') != std::string::npos || key.find('\n') != std::string::npos)
      throw std::invalid_argument("journal key must not contain tabs or newlines");
    entries_[key] = e;
    std::ofstream out(path_, std::ios::app);
    char numbers[64];
    std::snprintf(numbers, sizeof(numbers), "%.9g\t%.3f", e.accuracy, e.seconds);
    out << key << '\t' << numbers << '\t' << fingerprint_ << '\n';
    out.flush();
    if (!out) throw std::runtime_error("cannot append to journal '" + path_ + "'");
  }

 private:
  std::string path_, fingerprint_;
  std::map<std::string, JournalEntry> entries_;
};

}  // namespace surf::bench
