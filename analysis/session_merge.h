#pragma once
// Merging session databases into one file holding every distinct session.
#include <string>
#include <vector>

#include "stimuli/result.h"

namespace plm::analysis {

struct MergeReport {
  int files = 0;     // databases read
  int sessions = 0;  // distinct sessions written
  std::vector<std::string> warnings;  // sessions given more than once (the first copy is kept)
};

// Checks every input as the analysis does (load_study: integrity, version, one
// stimulus set), then writes a new database at `out` (refuses an existing
// file) with SessionDb::create_empty and copies each input into it; a session
// already copied is skipped, so duplicates count once.
Result<MergeReport> merge_sessions(const std::vector<std::string>& inputs, const std::string& out);

}  // namespace plm::analysis
