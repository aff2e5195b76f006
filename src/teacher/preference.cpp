#include "surf/teacher/preference.h"

#include "surf/common/check.h"

namespace surf::teacher {

int label_value(Preference preference) {
  switch (preference) {
    case Preference::kFirst:
      return 0;
    case Preference::kSecond:
      return 1;
    case Preference::kEqual:
      return -1;
    case Preference::kSkip:
      break;
  }
  throw std::invalid_argument("a skipped pair has no label value");
}

Preference preference_from_label(int label) {
  if (label == 0) return Preference::kFirst;
  if (label == 1) return Preference::kSecond;
  if (label == -1) return Preference::kEqual;
  throw std::invalid_argument(str("preference label must be 0, 1 or -1, got ", label));
}

std::string to_string(Preference preference) {
  switch (preference) {
    case Preference::kFirst:
      return "first";
    case Preference::kSecond:
      return "second";
    case Preference::kEqual:
      return "equal";
    case Preference::kSkip:
      return "skip";
  }
  return "?";
}

Preference parse_preference(const std::string& text) {
  if (text == "first") return Preference::kFirst;
  if (text == "second") return Preference::kSecond;
  if (text == "equal") return Preference::kEqual;
  if (text == "skip") return Preference::kSkip;
  throw std::invalid_argument(str("unknown preference '", text, "' (expected first|second|equal|skip)"));
}

}  // namespace surf::teacher
