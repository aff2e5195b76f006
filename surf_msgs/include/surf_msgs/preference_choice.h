// PreferenceLabel::choice <-> surf::teacher::Preference: the one conversion every node package uses (the reward
// node reads labels, the scripted teacher writes them). Header-only.
#pragma once

#include <surf_msgs/PreferenceLabel.h>

#include <stdexcept>
#include <string>

#include "surf/teacher/preference.h"

namespace surf_msgs {

// Throws std::invalid_argument for a value that is none of FIRST, SECOND, EQUAL, SKIP.
inline surf::teacher::Preference from_choice(uint8_t choice) {
  switch (choice) {
    case PreferenceLabel::FIRST: return surf::teacher::Preference::kFirst;
    case PreferenceLabel::SECOND: return surf::teacher::Preference::kSecond;
    case PreferenceLabel::EQUAL: return surf::teacher::Preference::kEqual;
    case PreferenceLabel::SKIP: return surf::teacher::Preference::kSkip;
  }
  throw std::invalid_argument("label choice " + std::to_string(int(choice)) +
                              " is none of FIRST=0, SECOND=1, EQUAL=2, SKIP=3");
}

inline uint8_t to_choice(surf::teacher::Preference preference) {
  switch (preference) {
    case surf::teacher::Preference::kFirst: return PreferenceLabel::FIRST;
    case surf::teacher::Preference::kSecond: return PreferenceLabel::SECOND;
    case surf::teacher::Preference::kEqual: return PreferenceLabel::EQUAL;
    case surf::teacher::Preference::kSkip: return PreferenceLabel::SKIP;
  }
  throw std::invalid_argument("unknown preference");
}

}  // namespace surf_msgs
