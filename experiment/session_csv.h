#pragma once
// The per-session CSV: when a session ends completed, plm-experiment writes
// its tidy trial table (docs/plm-analyze.md#export, one row per attempt, the
// same bytes as `plm-analyze export SESSION.sqlite --csv FILE`) beside the
// database, as labs used to PsychoPy expect one file per participant. The
// database stays the record; an aborted or crashed session gets no CSV until
// it is resumed to completion. Study configuration key `session_csv` (default
// true) turns it off.
#include <iosfwd>
#include <string>

#include "schema/session_db.h"
#include "stimuli/result.h"

namespace plm::experiment {

struct StudyConfig;

// The CSV's path beside a database: "P01.sqlite" -> "P01.csv" (the extension
// replaced; a name without one gets ".csv" appended).
std::string session_csv_path(const std::string& db_path);

// Writes the session's table to session_csv_path(db.path()): into a temporary
// file beside it, then renamed, so a reader never sees half a file. A file
// already at that path is moved aside to FILE.bak-<timestamp> (its new name in
// `moved_aside`), never overwritten. Returns the path written.
Result<std::string> write_session_csv(const schema::SessionDb& db, std::string* moved_aside = nullptr);

// After a session ended completed: writes its CSV when `c.session_csv`, says
// so on `out` and returns the exit code, 0, or 1 when it could not be written
// (one line on `err`; the database still holds every trial).
int finish_session_csv(const schema::SessionDb& db, const StudyConfig& c, std::ostream& out, std::ostream& err);

}  // namespace plm::experiment
