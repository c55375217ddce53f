#include "metric/choice_trials.h"

#include <algorithm>
#include <fstream>
#include <map>
#include <sstream>

namespace plm {

namespace {

const char* const kColumns[] = {"session_uuid", "participant", "trial",       "attempt",     "outcome",
                                "top_left",     "top_right",   "bottom_left", "bottom_right", "chosen_1",
                                "chosen_2",     "rt_ms",       "first_click_ms", "dropped_frames"};
constexpr int kColumnCount = 14;

// Splits one CSV record (RFC 4180) starting at `pos`; advances pos past its
// line end and counts the physical lines it spans. False on an unterminated quote.
bool next_record(const std::string& text, size_t& pos, std::vector<std::string>& fields, int& lines) {
  fields.assign(1, "");
  bool quoted = false;
  lines = 1;
  while (pos < text.size()) {
    const char ch = text[pos++];
    if (quoted) {
      if (ch == '"' && pos < text.size() && text[pos] == '"') fields.back() += '"', ++pos;
      else if (ch == '"') quoted = false;
      else fields.back() += ch, lines += ch == '\n';
    } else if (ch == '"') {
      quoted = true;
    } else if (ch == ',') {
      fields.emplace_back();
    } else if (ch == '\n') {
      return true;
    } else if (ch != '\r') {
      fields.back() += ch;
    }
  }
  return !quoted;
}

int intern(std::vector<std::string>& names, std::map<std::string, int>& index, const std::string& s) {
  auto [it, added] = index.emplace(s, static_cast<int>(names.size()));
  if (added) names.push_back(s);
  return it->second;
}

}  // namespace

Result<ChoiceTrials> parse_choice_trials(const std::string& text, const std::string& file) {
  ChoiceTrials out;
  std::map<std::string, int> walker_index, participant_index;
  size_t pos = 0;
  int line = 1, span = 1;
  std::vector<std::string> f;
  auto at = [&](int l) { return "line " + std::to_string(l); };
  if (!next_record(text, pos, f, span) || f.size() < kColumnCount)
    return InputError{file, at(1), "expected the tidy trial header (plm-analyze export) with at least 14 columns"};
  for (int c = 0; c < kColumnCount; ++c)
    if (f[c] != kColumns[c])
      return InputError{file, at(1), "column " + std::to_string(c + 1) + " is '" + f[c] + "', expected '" +
                                         kColumns[c] + "' (plm-analyze export writes the tidy header)"};
  const auto practice_it = std::find(f.begin(), f.end(), "practice");
  const int practice_col = practice_it == f.end() ? -1 : static_cast<int>(practice_it - f.begin());
  const size_t header_width = f.size();
  line += span;
  while (pos < text.size()) {
    const int here = line;
    if (!next_record(text, pos, f, span)) return InputError{file, at(here), "unterminated quoted field"};
    line += span;
    if (f.size() == 1 && f[0].empty()) continue;  // blank line
    if (f.size() != header_width)
      return InputError{file, at(here), std::to_string(f.size()) + " fields, the header has " +
                                            std::to_string(header_width)};
    if (practice_col >= 0 && f[practice_col] != "0" && f[practice_col] != "") {
      if (f[practice_col] != "1") return InputError{file, at(here), "practice must be 0 or 1, not '" + f[practice_col] + "'"};
      ++out.skipped_practice;
      continue;
    }
    const std::string& outcome = f[4];
    if (outcome != "answered") {
      if (outcome != "timeout" && outcome != "aborted")
        return InputError{file, at(here), "outcome '" + outcome + "' is not answered, timeout or aborted"};
      ++out.skipped_unanswered;
      continue;
    }
    if (f[1].empty()) return InputError{file, at(here), "empty participant"};
    ChoiceTrial t;
    for (int k = 0; k < 4; ++k) {
      if (f[5 + k].empty()) return InputError{file, at(here), std::string("empty ") + kColumns[5 + k]};
      for (int j = 0; j < k; ++j)
        if (f[5 + j] == f[5 + k])
          return InputError{file, at(here), "walker '" + f[5 + k] + "' is shown twice in one trial"};
    }
    int chosen_pos[2];
    for (int c = 0; c < 2; ++c) {
      const std::string& id = f[9 + c];
      chosen_pos[c] = -1;
      for (int k = 0; k < 4; ++k)
        if (f[5 + k] == id) chosen_pos[c] = k;
      if (chosen_pos[c] < 0)
        return InputError{file, at(here), std::string(kColumns[9 + c]) + " '" + id +
                                              "' is not one of the four walkers shown"};
    }
    if (chosen_pos[0] == chosen_pos[1]) return InputError{file, at(here), "chosen_1 and chosen_2 are the same walker"};
    const int lo = std::min(chosen_pos[0], chosen_pos[1]), hi = std::max(chosen_pos[0], chosen_pos[1]);
    for (int p = 0; p < 6; ++p)
      if (kTrialPairs[p][0] == lo && kTrialPairs[p][1] == hi) t.chosen = p;
    for (int k = 0; k < 4; ++k) t.walkers[k] = intern(out.walkers, walker_index, f[5 + k]);
    t.participant = intern(out.participants, participant_index, f[1]);
    out.trials.push_back(t);
  }
  if (out.trials.empty()) return InputError{file, "", "no answered non-practice trials to fit"};
  return out;
}

Result<ChoiceTrials> load_choice_trials(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return InputError{path, "", "cannot open trial CSV"};
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_choice_trials(ss.str(), path);
}

Result<ChoiceTrials> reindex_walkers(const ChoiceTrials& t, const std::vector<std::string>& ids,
                                     const std::string& file) {
  std::vector<int> map(t.walkers.size(), -1);
  for (size_t w = 0; w < t.walkers.size(); ++w) {
    for (size_t i = 0; i < ids.size(); ++i)
      if (ids[i] == t.walkers[w]) map[w] = static_cast<int>(i);
    if (map[w] < 0) return InputError{file, "", "walker '" + t.walkers[w] + "' is not in the stimulus set"};
  }
  ChoiceTrials out = t;
  out.walkers = ids;
  for (ChoiceTrial& trial : out.trials)
    for (int& w : trial.walkers) w = map[w];
  return out;
}

PairCounts count_pairs(const ChoiceTrials& t) {
  const int W = static_cast<int>(t.walkers.size());
  std::vector<int> shown(W * W, 0), chosen(W * W, 0);
  auto key = [&](int a, int b) { return std::min(a, b) * W + std::max(a, b); };
  for (const ChoiceTrial& trial : t.trials)
    for (int p = 0; p < 6; ++p) {
      const int k = key(trial.walkers[kTrialPairs[p][0]], trial.walkers[kTrialPairs[p][1]]);
      ++shown[k];
      chosen[k] += p == trial.chosen;
    }
  PairCounts out;
  for (int a = 0; a < W; ++a)
    for (int b = a + 1; b < W; ++b)
      if (shown[a * W + b] > 0) {
        out.pairs.emplace_back(a, b);
        out.shown.push_back(shown[a * W + b]);
        out.chosen.push_back(chosen[a * W + b]);
      }
  return out;
}

}  // namespace plm
