// Who answers a pixel run's queries (docs/pixels.md, "Human and outside teachers"): by default the perfect
// teacher on the replay's true rewards (label_pixel_pairs), or a replacement such as agent_node's exchange with
// the GUI or an outside teacher over the ROS graph. The reward training after the answers is the same either way.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "surf/loop/pixel_preferences.h"
#include "surf/rl/frame_replay.h"

namespace surf {

// A pair the teacher left without a usable label: not trained on, but counted against the budget (asked).
// The pixel loss has hard labels only, so an EQUAL answer is also a skip (docs/pixels.md).
constexpr int kPixelNoLabel = -1;

// One session's questions: `pairs` (unlabelled) index into `replay` with `spec`'s segment layout.
struct PixelLabelRequest {
  int round = 0;              // 0-based session index
  int budget_left = 0;        // queries that may still be asked after this session
  const rl::FrameReplay* replay = nullptr;
  const PixelQuerySpec* spec = nullptr;
  const std::vector<PixelPair>* pairs = nullptr;
};

// Returns one label per pair: 1 (the second segment is better), 0 (the first) or kPixelNoLabel. Any other
// value, or a reply of the wrong length, stops the run with std::runtime_error naming it.
using PixelLabeller = std::function<std::vector<int>(const PixelLabelRequest&)>;

// The oracle's labels for `request` (label_pixel_pairs: ties go to the first segment), as a labeller would give.
std::vector<int> perfect_pixel_labels(const PixelLabelRequest& request);

}  // namespace surf
