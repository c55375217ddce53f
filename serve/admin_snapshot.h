#pragma once
// A consistent copy of one session database while plm-serve may be writing
// it: SQLite's online backup API copies the file's last committed state
// (the -wal's commits included) into memory, which is then serialised to the
// bytes of one self-contained database file (no -wal needed beside it).
#include <optional>
#include <string>

#include "stimuli/result.h"

namespace plm::serve {

// The bytes of a copy of the session database at `path`, opened read-only
// through the schema layer (which checks it and writes nothing beside it).
Result<std::string> session_snapshot(const std::string& path);

// The same for a session in a PostgreSQL database (plm-serve --db URL): the
// participant's session copied into a lab-format file in the temporary
// folder (as plm-analyze export writes it), read back and removed again.
// nullopt when the database holds no session of `participant`.
Result<std::optional<std::string>> database_session_snapshot(const std::string& url, const std::string& participant);

}  // namespace plm::serve
