#pragma once
// Which data counts: answered, non-practice attempts of completed sessions (or
// also of aborted/crashed ones) answered by one responder (a person's session
// resumed with a simulated observer is left out unless asked for) who is a
// person (simulated sessions only when asked for), minus
// excluded participants, by name or by criteria, each exclusion with its reason.
#include <optional>
#include <string>
#include <vector>

#include "analysis/choice.h"
#include "analysis/study.h"
#include "stimuli/result.h"

namespace plm::analysis {

struct InclusionOptions {
  bool include_incomplete = false;            // also answered trials of running/aborted/crashed sessions
  bool include_mixed = false;                 // also sessions answered by more than one responder (attempt.responder)
  bool include_simulated = false;             // also sessions answered only by a simulated observer (pilots, CI)
  std::vector<std::string> exclude;           // participant ids
  std::optional<double> max_median_rt_s;      // exclude a participant whose median RT exceeds this, seconds
  std::optional<double> max_timeout_share;    // exclude a participant whose timeouts / attempts exceeds this
};

// What each participant did (non-practice attempts of their counted sessions).
struct ParticipantStats {
  std::string participant;
  std::vector<std::string> sessions;  // uuids
  int answered = 0, timeouts = 0, aborted = 0;
  double median_rt_s = 0;     // of answered trials (second click); NaN when none
  double timeout_share = 0;   // timeouts / (answered + timeouts)
  int dropped_frames = 0;     // summed over their attempts
  std::string excluded;       // "" when included, else the reason
};

struct Exclusion {
  std::string session_uuid, participant, file, reason;
};

struct Selection {
  std::vector<Choice> choices;             // Choice::participant indexes `participants`
  std::vector<std::string> participants;   // included participant ids
  std::vector<int> sessions;               // included indices into Study::sessions
  std::vector<Exclusion> exclusions;       // sessions left out, with the reason
  std::vector<ParticipantStats> stats;     // every participant seen, included or not
  std::vector<double> rts_s;               // every counted response time, seconds
};

// Applies the rules above. Fails when an included session has no answered
// trial (named by file and uuid) or when nothing is left to analyse.
Result<Selection> select_trials(const Study& study, const InclusionOptions& options);

}  // namespace plm::analysis
