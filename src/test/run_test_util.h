// Helpers of the tests that run whole experiments in process and compare run folders (loop_resume_test,
// loop_pixel_run_test, loop_pixel_pebble_test): file bytes, CSV rows without their wall-clock columns, a fresh
// scratch folder, and recorder options that print nothing.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "surf/loop/run_recorder.h"

namespace surf::test {

inline std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  EXPECT_TRUE(in.good()) << path;
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// The CSV rows without their last `drop_last_columns` columns (wall_s, a round's seconds: wall-clock times).
inline std::vector<std::string> rows_without_times(const std::string& path, int drop_last_columns = 1) {
  std::istringstream lines(read_bytes(path));
  std::vector<std::string> rows;
  for (std::string line; std::getline(lines, line);) {
    for (int i = 0; i < drop_last_columns; ++i) line = line.substr(0, line.rfind(','));
    rows.push_back(line);
  }
  return rows;
}

// <temp>/<prefix><name>, emptied.
inline std::string fresh_folder(const std::string& prefix, const std::string& name) {
  const std::string folder = (std::filesystem::temp_directory_path() / (prefix + name)).string();
  std::filesystem::remove_all(folder);
  return folder;
}

inline RunRecorderOptions quiet(const std::string& folder, bool resume = false) {
  static std::ostringstream sink;
  RunRecorderOptions options;
  options.folder = folder;
  options.progress_every_s = 0;
  options.progress = &sink;
  options.resume = resume;
  return options;
}

}  // namespace surf::test
