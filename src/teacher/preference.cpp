#include "surf/teacher/preference.h"

#include "surf/common/check.h"
#include "surf/common/enum_names.h"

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

namespace {
constexpr EnumTable<Preference, 4> kPreferences = {{{Preference::kFirst, "first"},
                                                   {Preference::kSecond, "second"},
                                                   {Preference::kEqual, "equal"},
                                                   {Preference::kSkip, "skip"}}};
}  // namespace

std::string to_string(Preference preference) { return enum_name(kPreferences, preference); }
Preference parse_preference(const std::string& text) { return parse_enum(kPreferences, text, "preference"); }

}  // namespace surf::teacher
