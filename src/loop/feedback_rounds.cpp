#include "surf/loop/feedback_rounds.h"

#include <algorithm>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "surf/common/check.h"

namespace surf {

namespace {

std::vector<std::string> cells(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream s(line);
  for (std::string c; std::getline(s, c, ',');) out.push_back(c);
  return out;
}

int64_t integer(const std::string& text, const std::string& where) {
  size_t used = 0;
  long long v = 0;
  try {
    v = std::stoll(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size()) throw std::runtime_error(str(where, ": '", text, "' is not an integer"));
  return v;
}

}  // namespace

std::vector<FeedbackRoundRow> read_feedback_rounds(const std::string& feedback_csv) {
  std::ifstream in(feedback_csv);
  if (!in.good()) throw std::runtime_error(str("no ", feedback_csv, " (the run's feedback rounds)"));
  std::string line;
  std::getline(in, line);
  const std::vector<std::string> header = cells(line);
  const auto column = [&](const std::string& name) {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end()) throw std::runtime_error(str(feedback_csv, ": no column '", name, "'"));
    return static_cast<size_t>(it - header.begin());
  };
  const size_t round_col = column("round"), step_col = column("step"), labelled_col = column("labelled");
  std::vector<FeedbackRoundRow> out;
  for (int row = 2; std::getline(in, line); ++row) {
    const std::vector<std::string> c = cells(line);
    const std::string where = str(feedback_csv, " line ", row);
    if (c.size() != header.size())
      throw std::runtime_error(str(where, ": ", c.size(), " cells, the header has ", header.size()));
    out.push_back({static_cast<int>(integer(c[round_col], where)), integer(c[step_col], where),
                   integer(c[labelled_col], where)});
  }
  return out;
}

std::vector<int> round_of_each_pair(const std::vector<FeedbackRoundRow>& rounds, int64_t pairs, int64_t total_added,
                                    const std::string& what) {
  int64_t labelled = 0;
  for (const auto& r : rounds) labelled += r.labelled;
  if (total_added != pairs || pairs != labelled)
    throw std::runtime_error(str(what, " holds ", pairs, " pairs (", total_added, " added), feedback.csv's rounds ",
                                 "labelled ", labelled, ": the pairs cannot be matched to rounds"));
  std::vector<int> out;
  out.reserve(static_cast<size_t>(pairs));
  for (size_t r = 0; r < rounds.size(); ++r)
    for (int64_t k = 0; k < rounds[r].labelled; ++k) out.push_back(static_cast<int>(r));
  return out;
}

}  // namespace surf
