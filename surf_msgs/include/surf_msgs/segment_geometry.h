// SegmentPairQuery <-> surf::SegmentGeometry: the message carries the judged window as label_window_start
// (= the margin stored before it) and label_window_steps (= the judged steps); the segments hold
// label_window_steps + 2 * label_window_start steps. Header-only, for every node package.
#pragma once

#include <surf_msgs/SegmentPairQuery.h>

#include "surf/common/segment_geometry.h"

namespace surf_msgs {

inline surf::SegmentGeometry segment_geometry(const SegmentPairQuery& query) {
  surf::SegmentGeometry g;
  g.label_steps = static_cast<int>(query.label_window_steps);
  g.margin = static_cast<int>(query.label_window_start);
  return g;
}

inline void set_segment_geometry(SegmentPairQuery& query, const surf::SegmentGeometry& g) {
  query.label_window_start = static_cast<uint32_t>(g.label_start());
  query.label_window_steps = static_cast<uint32_t>(g.label_steps);
}

}  // namespace surf_msgs
