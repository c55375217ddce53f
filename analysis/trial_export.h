#pragma once
// The tidy trial table of docs/plm-analyze.md: one row per attempt (timeouts included).
#include <string>

#include "analysis/study.h"
#include "stimuli/result.h"

namespace plm::analysis {

// The fixed leading columns, in order; more follow (practice, status, input_method).
extern const char* const kTidyColumns;

// The table as CSV text: columns kTidyColumns then practice,session_status,
// input_method; walkers by id; chosen and times empty when absent (timeouts);
// rt_ms = second click, first_click_ms = first click, both from onset, in ms.
std::string tidy_trials_csv(const Study& study);

// Writes tidy_trials_csv to `path`.
Status write_tidy_trials(const std::string& path, const Study& study);

}  // namespace plm::analysis
