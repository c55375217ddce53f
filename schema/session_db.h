#pragma once
// The session database: one SQLite file per session (schema in
// schema/migrations/*.sql, compiled in; version in PRAGMA user_version; WAL;
// foreign keys on; one transaction per attempt). All SQL lives in schema/.
// A SessionDb can also stand for a session held by another engine
// (SessionDb::on_engine, e.g. PostgreSQL in schema/pg_session_db.h), so the
// code that writes sessions through it runs unchanged on either.
#include <array>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "schema/session_records.h"
#include "schema/session_storage.h"
#include "stimuli/result.h"

struct sqlite3;

namespace plm::schema {

// The newest schema version this build writes and reads.
int latest_schema_version();

// ISO 8601 UTC "now", e.g. 2026-12-13T10:31:02.123Z
std::string utc_now_iso8601();
// A random RFC 4122 version-4 UUID.
std::string new_uuid();

class StatementCache;  // schema/session_db.cpp

class SessionDb final : public SessionStorage {
 public:
  // Creates a new database at `path` (refuses an existing file), applies the
  // migrations in one transaction, then writes the session row and the whole
  // plan in another.
  // On failure (a full disk) the file is removed again: nothing is left behind.
  static Result<SessionDb> create(const std::string& path, const SessionInfo& info,
                                  const std::vector<PlannedScreen>& plan);
  // Opens an existing session for writing (resume). Checks integrity and version.
  static Result<SessionDb> open_for_append(const std::string& path);
  // How a read-only handle reaches the file. `automatic` picks per file, so
  // that reading writes nothing beside it when it can (read-only storage, a
  // mode-444 file): `immutable` when no -wal/-shm exists (no writer is
  // connected and every commit is in the file), `shared` (the live writer's
  // WAL index) when they exist in a writable folder, else `snapshot` (a
  // private copy of the file and its -wal, read in memory).
  enum class ReadAccess { automatic, immutable, shared, snapshot };
  // Opens read-only for analysis: checks it is SQLite, integrity_check ok, a
  // known schema version (older ones migrated in memory), refuses newer ones.
  static Result<SessionDb> open_read_only(const std::string& path, ReadAccess access = ReadAccess::automatic);

  // A handle whose every write and read goes to `engine` (a session another
  // engine holds, e.g. schema/pg_session_db.h); path() is the engine's name().
  static SessionDb on_engine(std::unique_ptr<SessionStorage> engine);

  SessionDb(SessionDb&&) noexcept;
  SessionDb& operator=(SessionDb&&) noexcept;
  ~SessionDb();

  const std::string& path() const { return path_; }
  const std::string& name() const override { return path_; }
  int schema_version() const override;

  // Each write is its own transaction, committed before returning and then
  // checkpointed into the file, so that the file alone holds it at rest.
  Status append_attempt(const AttemptRecord& a) override;
  Status append_event(const EventRecord& e) override;
  Status set_status(SessionStatus status, const std::string& ended_at) override;
  // Records the display once the window is up (vendor/renderer "" headless).
  Status set_display(const std::string& gl_vendor, const std::string& gl_renderer,
                     int screen_width, int screen_height, double refresh_hz) override;
  // Records the participant's demographic answers (a JSON object, as
  // experiment/demographics.h makes it; "" stores NULL), e.g. once the
  // in-window form is filled in after the session was created.
  Status set_demographics(const std::string& demographics_json) override;
  // Records the stimulus size of this start (a JSON object, as
  // experiment/visual_angle.h makes it; schema version 4). A resumed session
  // overwrites it, as the display columns.
  Status set_stimulus_size(const std::string& stimulus_size_json) override;
  // Appends the rows of one pre-session check, in one transaction.
  Status append_checks(const std::vector<CheckRecord>& rows) override;
  // The session this handle writes to (create / open_for_append); "" for
  // read-only or merged handles.
  const std::string& session_uuid() const override { return engine_ ? engine_->session_uuid() : session_uuid_; }

  // Readers. `uuid` selects one session of a merged file; "" means the only
  // session (an error when the file holds none or several).
  Result<SessionInfo> session(const std::string& uuid = "") const override;
  Result<std::vector<PlannedScreen>> plan(const std::string& uuid = "") const override;
  // Ordered by practice, trial, attempt.
  Result<std::vector<AttemptRecord>> attempts(const std::string& uuid = "") const override;
  Result<std::vector<EventRecord>> events(const std::string& uuid = "") const override;
  // The session's stimulus_size JSON ("" when none was recorded) and its
  // check rows in the order they were stored.
  Result<std::string> stimulus_size(const std::string& uuid = "") const override;
  Result<std::vector<CheckRecord>> checks(const std::string& uuid = "") const override;

  // Copies every session here (session, plan, attempts, events) into `target`,
  // which must be an open writable database of the same schema version.
  Status copy_into(SessionDb& target) const;
  // Copies session `uuid` of `source` (any engine) into this writable
  // database in one transaction; a session already here is skipped (false).
  Result<bool> copy_session_from(const SessionStorage& source, const std::string& uuid);
  // An empty database with the current schema (no session yet), for merging.
  static Result<SessionDb> create_empty(const std::string& path);
  // Every session uuid in this database (a merged file holds many).
  Result<std::vector<std::string>> session_uuids() const override;

  sqlite3* handle() const { return db_; }

 private:
  SessionDb(sqlite3* db, std::string path) : db_(db), path_(std::move(path)) {}
  // A new file at the current schema, with `fill` run in the same transaction.
  static Result<SessionDb> create_filled(const std::string& path, const std::function<Status(sqlite3*)>& fill);
  Result<std::string> resolve_uuid(const std::string& uuid) const;
  Status update_status(SessionStatus status, const std::string& ended_at);
  // Closes and deletes the file being created (and its -wal/-shm); returns `e`.
  InputError close_and_remove(InputError e);
  // Drops the kept statements (before the connection is closed).
  void forget_statements();
  sqlite3* db_ = nullptr;
  std::string path_;
  std::string session_uuid_;
  std::unique_ptr<SessionStorage> engine_;  // set by on_engine: everything goes there
  // The per-trial writes' prepared statements, kept for the connection's life.
  struct ForgetStatements {
    void operator()(StatementCache* c) const;
  };
  std::unique_ptr<StatementCache, ForgetStatements> statements_;
};

}  // namespace plm::schema
