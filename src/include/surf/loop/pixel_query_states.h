// The simulator states and true observations of a pixel run's recent training episodes, by episode id: the frame
// replay holds frames only, but a GUI or an outside teacher renders a pixel query's clips from states. agent_node
// records every training step here and saves the log with each checkpoint, so that queries asked after a resume
// still carry states for the episodes before it. ROS-free (the node converts to and from surf_msgs).
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "surf/tasks/task.h"

namespace surf {

class PixelQueryStates {
 public:
  struct Episode {
    std::vector<SimState> states;  // before each training step, from step 0
    std::vector<float> obs;        // the true observations, obs_dim per step
    int obs_dim = 0;
  };

  // Keeps the latest `keep_episodes` episodes (>= 1): the ones a query can come from.
  explicit PixelQueryStates(size_t keep_episodes);

  // Training step `episode_step` of episode `episode`. A step that does not follow the episode's last recorded
  // one (a resumed run repeating the steps after its checkpoint) starts the episode's log again; an episode
  // whose step 0 was never seen (begun before a resume without a saved log) gets no states.
  void record(uint64_t episode, int episode_step, const float* obs, int obs_dim, SimState state_before);
  // The episode's log when it holds every step in [first_step, first_step + steps), else null.
  const Episode* covering(uint64_t episode, int first_step, int steps) const;
  size_t episodes() const { return episodes_.size(); }
  size_t keep_episodes() const { return keep_; }

  // Writes the log to `path` (atomically); load() replaces this log with the one saved. load throws
  // std::runtime_error naming the file when it is unreadable, corrupt, or saved for another episode count.
  void save(const std::string& path) const;
  void load(const std::string& path);

 private:
  size_t keep_;
  std::map<uint64_t, Episode> episodes_;
};

}  // namespace surf
