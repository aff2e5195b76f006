// The simulator states of the reward node's recent episodes on disk, one file per episode
// (<dir>/<episode>.states), so that the write-ahead journal does not have to carry them: they are ~1 KB per step
// and only the episodes the queries are cut from (the last 100) need them. Files of evicted episodes are deleted.
// Record: payload length (u32), the serialized surf_msgs/SimState.
#pragma once

#include <surf_msgs/SimState.h>

#include <cstdint>
#include <string>
#include <vector>

namespace surf_reward {

class EpisodeStateLog {
 public:
  explicit EpisodeStateLog(std::string dir);  // creates `dir` if needed
  const std::string& dir() const { return dir_; }

  // Appends `states` to the episode's file; returns once they are on disk (fflush + fsync). Throws
  // std::runtime_error otherwise.
  void append(uint64_t episode, const std::vector<const surf_msgs::SimState*>& states);
  // The states recorded for `episode` (none if it has no file). A torn last record (a crash while writing) is
  // dropped and reported in `warning`; any other damage throws std::runtime_error naming the file.
  std::vector<surf_msgs::SimState> read(uint64_t episode, std::string* warning) const;
  // Rewrites the episode's file with its first `count` states (after a crash between this log and the journal,
  // it can hold states of transitions the journal never acknowledged).
  void truncate(uint64_t episode, size_t count);
  void remove(uint64_t episode);
  // Deletes the files of every episode < `episode` (left behind by a crash before their removal).
  void remove_before(uint64_t episode);

 private:
  std::string path(uint64_t episode) const;
  std::string dir_;
};

}  // namespace surf_reward
