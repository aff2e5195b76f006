// Runs `rosbag record` of a run's topics into <run folder>/run.bag as a child process (the graph's recorder:
// it sees every node's messages), and stops it cleanly (SIGINT: the bag is closed and indexed).
#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

namespace surf_agent {

class BagRecorder {
 public:
  // Starts the recorder; throws when it cannot be started.
  BagRecorder(const std::string& bag_path, const std::vector<std::string>& topics);
  // Stops it (SIGINT, then waits up to 30 s, then SIGKILL).
  ~BagRecorder();
  void stop();
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  pid_t pid_ = -1;
};

}  // namespace surf_agent
