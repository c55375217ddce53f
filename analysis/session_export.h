#pragma once
// Session records converted to lab-format session files: one SQLite database
// per session (docs/session-database.md), e.g. an online study's PostgreSQL
// database turned into the folder a lab would have, for archiving, sharing or
// any tool that reads session files.
#include <string>
#include <vector>

#include "stimuli/result.h"

namespace plm::analysis {

struct SessionFilesReport {
  int sessions = 0;                  // files written
  std::vector<std::string> written;  // their paths, in session order
  std::vector<std::string> warnings;
};

// Checks every input as the analysis does (load_study), then writes
// DIR/<participant>.sqlite per distinct session (DIR/<participant>-<uuid>.sqlite
// when a participant has several; <uuid>.sqlite when the id is not file-safe).
// DIR is created when missing (its parent must exist); an existing file is
// never overwritten: it is refused before anything is written.
Result<SessionFilesReport> export_session_files(const std::vector<std::string>& inputs, const std::string& dir);

}  // namespace plm::analysis
