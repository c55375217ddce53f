#pragma once
// The tidy trial table of docs/plm-analyze.md: one row per attempt (timeouts
// included). The rows are written by schema/tidy_trials.h, the same writer
// plm-experiment uses for the per-session CSV beside a session's database.
#include <string>

#include "analysis/study.h"
#include "schema/tidy_trials.h"
#include "stimuli/result.h"

namespace plm::analysis {

// The fixed leading columns, in order; more follow (practice, status,
// input_method, then the demographic columns demo_<field>).
using schema::kTidyColumns;

// The table as CSV text: columns kTidyColumns then practice,session_status,
// input_method, then one demo_<field> column per demographic field of the
// sessions (first seen first); walkers by id; chosen and times empty when
// absent (timeouts); rt_ms = second click, first_click_ms = first click, both
// from onset, in ms.
std::string tidy_trials_csv(const Study& study);

// Writes tidy_trials_csv to `path`.
Status write_tidy_trials(const std::string& path, const Study& study);

}  // namespace plm::analysis
