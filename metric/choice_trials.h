#pragma once
// The trials a choice-model fit reads: the tidy trial CSV of `plm-analyze
// export` (docs/session-database.md). Only answered, non-practice attempts
// count; each one shows four walkers and names the chosen two of them.
#include <array>
#include <string>
#include <utility>
#include <vector>

#include "stimuli/result.h"

namespace plm {

// The six unordered pairs of a trial's four positions, in a fixed order
// (position indices: 0 top-left, 1 top-right, 2 bottom-left, 3 bottom-right).
constexpr int kTrialPairs[6][2] = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};

struct ChoiceTrial {
  std::array<int, 4> walkers{};  // indices into ChoiceTrials::walkers, by screen position
  int chosen = 0;                // which of kTrialPairs was chosen (0..5)
  int participant = 0;           // index into ChoiceTrials::participants
};

struct ChoiceTrials {
  std::vector<std::string> walkers;       // walker ids in first-seen order
  std::vector<std::string> participants;  // participant ids in first-seen order (CV and bootstrap units)
  std::vector<ChoiceTrial> trials;        // answered, non-practice attempts
  int skipped_practice = 0, skipped_unanswered = 0;
};

// Reads and validates the tidy CSV: header with the contract columns (any
// extra columns after them), RFC 4180 quoting, four distinct walkers, two
// distinct chosen walkers among them. Errors name the file and line.
Result<ChoiceTrials> load_choice_trials(const std::string& path);
Result<ChoiceTrials> parse_choice_trials(const std::string& text, const std::string& file);

// The same trials with walker indices renumbered to `ids` (e.g. a stimulus
// set's order); the error names a walker of the trials missing from ids.
Result<ChoiceTrials> reindex_walkers(const ChoiceTrials& t, const std::vector<std::string>& ids,
                                     const std::string& file);

// Every pair (a < b, walker indices) shown together in at least one trial,
// and per pair how often it was shown and chosen (the paper's D = 1 − chosen/shown).
struct PairCounts {
  std::vector<std::pair<int, int>> pairs;
  std::vector<int> shown, chosen;
};
PairCounts count_pairs(const ChoiceTrials& t);

}  // namespace plm
