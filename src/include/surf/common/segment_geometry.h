// The shape of one stored query segment, the one value every part of a run agrees on: the teacher judges
// `label_steps` steps (the config's feedback.segment, H), and SURF stores `margin` extra steps on each side
// (surf.window, w) so that its temporal crops can reach past the judged window. PEBBLE stores no margin.
//
//   stored segment:  [ margin | label_steps (judged) | margin ]     stored_steps() = H + 2w
//
// The messages carry it as SegmentPairQuery.label_window_start (= margin) and label_window_steps (= H), with the
// segment's own length (= stored_steps()).
#pragma once

#include <stdexcept>
#include <string>

namespace surf {

struct SegmentGeometry {
  int label_steps = 50;  // H: the steps a teacher judges
  int margin = 0;        // w: steps stored before and after them (SURF's crop reach)

  int stored_steps() const { return label_steps + 2 * margin; }
  int label_start() const { return margin; }

  // Throws std::invalid_argument naming the bad field.
  void validate() const {
    if (label_steps <= 0) throw std::invalid_argument("segment: label_steps must be > 0, got " + std::to_string(label_steps));
    if (margin < 0) throw std::invalid_argument("segment: margin must be >= 0, got " + std::to_string(margin));
  }
  bool operator==(const SegmentGeometry& o) const { return label_steps == o.label_steps && margin == o.margin; }
  bool operator!=(const SegmentGeometry& o) const { return !(*this == o); }
};

}  // namespace surf
