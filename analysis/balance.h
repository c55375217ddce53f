#pragma once
// The balance a study achieved over its counted trials (the answered real
// trials of the counted sessions, what the difference matrix is built from):
// how often each walker stood at each screen position, how often each walker
// and each pair appeared, and the counterbalancing the sessions record
// (session.participant_index, .counterbalancing; experiment/counterbalance.h).
// In summary.json under "balance" and in the report (docs/plm-analyze.md).
#include <array>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "analysis/inclusion.h"
#include "analysis/study.h"

namespace plm::analysis {

struct StudyBalance {
  int trials = 0;                                  // counted trials the counts are over
  std::vector<std::array<int, 4>> position_counts; // per walker (Study::walkers), by screen position
  // The Latin-square figure: max over walkers of (max - min of its four
  // position counts); 0 = every walker at every position equally often.
  int position_spread = 0;
  int worst_walker = -1;                           // a walker with that spread (-1: spread 0, or no trials)
  int cell_min = 0, cell_max = 0;                  // over every walker x position count
  std::vector<int> appearances;                    // per walker
  int appearance_min = 0, appearance_max = 0;
  int pair_min = 0, pair_max = 0;                  // times shown, over the pairs a < b

  // Counterbalancing of the counted sessions.
  int sessions = 0;                                // counted sessions
  int counterbalanced = 0;                         // of them with a participant index
  std::vector<std::string> schemes;                // distinct schemes recorded, sorted
  std::vector<int> participant_indices;            // sorted, repeats kept
  std::vector<int> repeated_indices;               // indices more than one counted session holds
  int complete_groups = 0;                         // latin_square: groups 4g..4g+3 all present
};

StudyBalance study_balance(const Study& study, const Selection& selection);

// The "balance" object of summary.json (walkers named by id):
// {trials, position_counts {id: [tl, tr, bl, br]}, position_spread,
//  worst_walker, cell_min, cell_max, cell_spread, appearances {id: n},
//  appearance_spread, pair_min, pair_max, pair_spread, counterbalancing
//  {sessions, counterbalanced, schemes, participant_indices, repeated_indices,
//  complete_groups}}.
nlohmann::json to_json(const StudyBalance& b, const std::vector<std::string>& walker_ids);

// One line for stdout and the report, e.g. "walker x screen position: every
// walker within 0 of equal (cells 18 to 18); pairs shown 35 to 46 times".
std::string balance_sentence(const StudyBalance& b);

}  // namespace plm::analysis
