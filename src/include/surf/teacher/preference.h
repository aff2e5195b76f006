// A teacher's answer about one segment pair, and its numeric label in the reference's convention.
#pragma once

#include <string>

namespace surf::teacher {

// Orientation (B-Pref): a pair is (sigma^0, sigma^1) = (first, second). kSecond <=> y = 1 <=> sigma^1 preferred.
// kEqual is stored as y = -1 (trained with the soft target (0.5, 0.5)); kSkip pairs are dropped.
enum class Preference { kFirst, kSecond, kEqual, kSkip };

// y of a stored label: kFirst -> 0, kSecond -> 1, kEqual -> -1. kSkip has no label (throws).
int label_value(Preference preference);
// Inverse of label_value: 0, 1, -1; anything else throws.
Preference preference_from_label(int label);
// "first" | "second" | "equal" | "skip".
std::string to_string(Preference preference);
Preference parse_preference(const std::string& text);

}  // namespace surf::teacher
