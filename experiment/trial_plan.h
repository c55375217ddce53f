#pragma once
// The trial plan: every screen a session may show, drawn from the seed at
// session start and stored in the database. Slots are shown in order; a
// timeout moves on to the next slot, so the plan holds spare slots.
#include <string>
#include <vector>

#include "experiment/study_config.h"
#include "schema/session_db.h"

namespace plm::experiment {

struct PlanRequest {
  std::vector<std::string> walker_ids;  // the stimulus set's walkers, >= 4
  std::string design = "random";        // "random" | "balanced"
  long long seed = 0;
  int practice_slots = 0;  // practice screens (slot 0.., practice = true)
  int slots = 0;           // real screens (slot 0.., practice = false)
  // balanced: screens are optimised in consecutive blocks of this many (the
  // study's trial count), so that the first `trials` screens are as even as
  // possible on their own. Must be >= 1.
  int balance_block = 63;
};

// The number of real slots generated for a study: the trials plus 2 x trials
// spare slots for timeouts and aborted attempts.
int default_slot_count(const StudyConfig& c);
int default_practice_slot_count(const StudyConfig& c);

// Draws the plan: practice screens first, then real ones. Each screen holds
// four distinct walkers by position and a start phase per walker in [0, 1).
//   random:   four distinct walkers uniformly at random, random positions.
//   balanced: per block of balance_block screens, greedily picks the quadruple
//             and position assignment that keep pair co-occurrence counts and
//             walker-by-position counts as even as possible (ties broken by the
//             seeded generator), then improves the block by seeded local search
//             on the sums of squared pair, appearance and position counts.
// Deterministic: the same request gives the same plan, and a longer request
// with the same seed extends a shorter one (the shorter is its prefix).
// Errors: unknown design, fewer than 4 walkers, duplicate ids.
Result<std::vector<schema::PlannedScreen>> make_plan(const PlanRequest& r);

// The plan of a study on a stimulus set (default slot counts).
Result<std::vector<schema::PlannedScreen>> make_study_plan(const StudyConfig& c,
                                                           const std::vector<std::string>& walker_ids,
                                                           long long seed);

}  // namespace plm::experiment
