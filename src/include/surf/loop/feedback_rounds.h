// A run's feedback rounds as its feedback.csv records them (RunRecorder: one row per round), and which of the
// learner's labelled pairs each round added: the store keeps pairs in the order they were labelled, so with
// nothing overwritten pair i belongs to the round whose cumulative `labelled` count first exceeds i.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace surf {

struct FeedbackRoundRow {
  int round = 0;
  int64_t step = 0;      // environment step of the round
  int64_t labelled = 0;  // pairs labelled (kept) in it
};

// Throws std::runtime_error naming the file and line on a missing file, column or malformed row.
std::vector<FeedbackRoundRow> read_feedback_rounds(const std::string& feedback_csv);

// The index into `rounds` of each of `pairs` stored pairs; throws std::runtime_error (with `what`, e.g. the
// store's path) when the rounds' labels do not add up to the store's size or pairs were overwritten
// (`total_added` != `pairs`).
std::vector<int> round_of_each_pair(const std::vector<FeedbackRoundRow>& rounds, int64_t pairs, int64_t total_added,
                                    const std::string& what);

}  // namespace surf
