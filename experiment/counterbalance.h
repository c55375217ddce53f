#pragma once
// Counterbalancing across the participants of a study (study configuration
// key `counterbalancing`, plm-experiment --participant-index).
//
// Scheme "latin_square": participant k (0-based) belongs to group g = k / 4
// and takes row r = k mod 4 of a cyclic Latin square of the four screen
// positions. The four participants of a group see the same screens, each with
// the walkers rotated by r (the walker the group's plan puts at position p is
// shown at (p + r) mod 4; positions are schema::Position), so over a complete
// group every walker stands at every position equally often. The group's
// screens come from the study's design:
//   random:   drawn from the group's plan seed;
//   balanced: the real screens are block g of one balanced chain drawn from
//             the study seed (each block evens pair, appearance and position
//             counts over the blocks of the groups before it), so pair
//             co-occurrence is even across groups too; the spare screens come
//             from the group's plan seed.
// Seeds are derived from the study's seed (the configuration's `seed`, which
// every session of the study shares) by bijections, so they are disjoint:
// each participant has an own session seed (start phases, practice screens,
// a simulated observer), each group an own plan seed.
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "schema/session_db.h"
#include "stimuli/json_reader.h"
#include "stimuli/result.h"

namespace plm::experiment {

struct StudyConfig;

struct StudyCounterbalancing {
  std::string scheme = "none";            // "none" | "latin_square"
  std::vector<std::string> participants;  // the study's participant ids; index = position in the list
  int participant_count = 0;              // or only a count (0 = the list's length)
  // The number of participants the study names (the list's length or the count).
  int size() const { return participants.empty() ? participant_count : int(participants.size()); }
};

// Reads the configuration's `counterbalancing` object through its reader
// (errors name the key, e.g. "study.json:key counterbalancing.scheme: ...").
void read_counterbalancing(JsonObjectReader& config, const std::string& key, StudyCounterbalancing& out);
nlohmann::json to_json(const StudyCounterbalancing& c);

// The seed derived from `study_seed` for item `k` of `domain` (participants,
// groups, the balanced chain): in [0, 2^63), one-to-one in k for a given seed
// and domain, so no two participants (or groups) share one.
enum class SeedDomain : unsigned { participant = 1, group = 2, chain = 3 };
long long derive_seed(long long study_seed, SeedDomain domain, long long k);

// One participant's place in a counterbalanced study.
struct Counterbalance {
  std::string scheme = "latin_square";
  std::string participant;    // the id (from the list when only an index was given)
  int participant_index = 0;  // 0-based
  int participants = 0;       // how many the study names
  long long study_seed = 0;
  long long session_seed = 0;  // derived per participant: session.seed
  long long plan_seed = 0;     // derived per group
  int group = 0, rotation = 0;
};

// The participant's place, or nullopt when the study does not counterbalance.
//   participant  --participant (may be empty when the list names it by index)
//   index        --participant-index
//   seed         --seed, else the configuration's seed: the study seed
//   config_file  names the configuration in errors
// Errors: an index without counterbalancing, out of range, disagreeing with
// the list; a participant not in the list; no index where only a count is
// given; no study seed.
Result<std::optional<Counterbalance>> assign_counterbalance(const StudyConfig& c, const std::string& config_file,
                                                           const std::string& participant,
                                                           std::optional<int> index,
                                                           std::optional<long long> seed);

// The participant's plan (the default slot counts of trial_plan.h): the
// group's screens with the positions rotated, start phases and practice
// screens from the participant's session seed.
Result<std::vector<schema::PlannedScreen>> make_counterbalanced_plan(const StudyConfig& c,
                                                                    const std::vector<std::string>& walker_ids,
                                                                    const Counterbalance& a);

// Copies the assignment into the session row (schema version 3 columns).
void record_counterbalance(const Counterbalance& a, schema::SessionInfo& info);
// Copies a recorded session's counterbalancing columns (a replay runs its plan).
void copy_counterbalance(const schema::SessionInfo& from, schema::SessionInfo& to);

}  // namespace plm::experiment
