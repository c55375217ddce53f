#pragma once
// What every storage engine of session records provides: the writes of one
// session (each committed before it returns) and the readers of the sessions
// it holds. SQLite files (schema/session_db.h) and a PostgreSQL database
// (schema/pg_session_db.h) both implement it, so the session code
// (experiment/session_log.h, plm-serve) and the readers of plm-analyze do not
// care where the records go. All SQL of either engine lives in schema/.
#include <memory>
#include <string>
#include <vector>

#include "schema/session_records.h"
#include "stimuli/result.h"

namespace plm::schema {

class SessionStorage {
 public:
  virtual ~SessionStorage() = default;

  // What errors name: the file path, or the database URL with its password masked.
  virtual const std::string& name() const = 0;
  // The session this handle writes to; "" for a read-only handle.
  virtual const std::string& session_uuid() const = 0;
  // The engine's own schema version (SQLite's user_version, or PostgreSQL's
  // migration table; the two engines number their migrations separately).
  virtual int schema_version() const = 0;

  // Writers: one transaction each, committed before returning.
  virtual Status append_attempt(const AttemptRecord& a) = 0;
  virtual Status append_event(const EventRecord& e) = 0;
  virtual Status set_status(SessionStatus status, const std::string& ended_at) = 0;
  virtual Status set_display(const std::string& gl_vendor, const std::string& gl_renderer, int screen_width,
                             int screen_height, double refresh_hz) = 0;
  virtual Status set_demographics(const std::string& demographics_json) = 0;
  virtual Status set_stimulus_size(const std::string& stimulus_size_json) = 0;
  virtual Status append_checks(const std::vector<CheckRecord>& rows) = 0;

  // Readers. `uuid` picks one session; "" means the handle's own session, or
  // the only one held (an error when there are none or several).
  virtual Result<std::vector<std::string>> session_uuids() const = 0;
  virtual Result<SessionInfo> session(const std::string& uuid = "") const = 0;
  virtual Result<std::vector<PlannedScreen>> plan(const std::string& uuid = "") const = 0;
  // Ordered by practice (practice first), trial, attempt.
  virtual Result<std::vector<AttemptRecord>> attempts(const std::string& uuid = "") const = 0;
  // In the order they were written.
  virtual Result<std::vector<EventRecord>> events(const std::string& uuid = "") const = 0;
  virtual Result<std::string> stimulus_size(const std::string& uuid = "") const = 0;
  virtual Result<std::vector<CheckRecord>> checks(const std::string& uuid = "") const = 0;
};

// Opens sessions for reading by what names them: a postgresql:// URL (the
// database of an online study, schema/pg_session_db.h) or a session file
// (SessionDb::open_read_only). Errors name the file or the masked URL.
Result<std::unique_ptr<SessionStorage>> open_storage_read_only(const std::string& path_or_url);
// What to print for `path_or_url`: the file as given, a URL with its password masked.
std::string storage_display_name(const std::string& path_or_url);

}  // namespace plm::schema
