#pragma once
// Session records in one PostgreSQL database (libpq): every session of a
// study in the lab's tables with a session key (schema/migrations/postgresql/),
// so several plm-serve processes can share one database. One writer per
// session across processes: the writer's connection holds a session-level
// advisory lock keyed by the participant id for as long as it runs the
// session; PostgreSQL frees it when the connection closes, also when the
// process is killed. Participant-controlled strings reach SQL only as
// parameters. See docs/session-database.md ("PostgreSQL").
#include <string>
#include <vector>

#include "schema/pg_connection.h"
#include "schema/session_storage.h"

namespace plm::schema {

// The newest PostgreSQL schema version this build writes and reads.
int latest_pg_schema_version();

class PgSessionDb final : public SessionStorage {
 public:
  // Brings the database at `url` to this build's schema: the missing
  // migrations in one transaction under an advisory lock, so servers started
  // together migrate once. Refuses a newer schema. (plm-serve at start.)
  static Status prepare(const std::string& url);
  // For reading (plm-analyze): the schema must be there, at a known version.
  static Result<PgSessionDb> open_read_only(const std::string& url);
  // Claims `participant`'s session on a connection of its own (the lock goes
  // with the handle). When another connection holds it, `held_elsewhere` is
  // set and an error returned.
  static Result<PgSessionDb> claim(const std::string& url, const std::string& participant, bool& held_elsewhere);

  PgSessionDb(PgSessionDb&&) noexcept = default;
  PgSessionDb& operator=(PgSessionDb&&) noexcept = default;

  // The claimed participant's session uuid; "" when there is none yet.
  Result<std::string> find_session() const;
  // Writes the session row and the whole plan in one transaction; the handle
  // then writes to it. The participant must be the claimed one.
  Status create(const SessionInfo& info, const std::vector<PlannedScreen>& plan);
  // Writes to the claimed participant's session `uuid` (a resume).
  void attach(const std::string& uuid) { session_uuid_ = uuid; }

  const std::string& name() const override { return conn_.name(); }
  const std::string& session_uuid() const override { return session_uuid_; }
  int schema_version() const override { return version_; }

  Status append_attempt(const AttemptRecord& a) override;
  Status append_event(const EventRecord& e) override;
  Status set_status(SessionStatus status, const std::string& ended_at) override;
  Status set_display(const std::string& gl_vendor, const std::string& gl_renderer, int screen_width,
                     int screen_height, double refresh_hz) override;
  Status set_demographics(const std::string& demographics_json) override;
  Status set_stimulus_size(const std::string& stimulus_size_json) override;
  Status append_checks(const std::vector<CheckRecord>& rows) override;

  // Every session in the database, by start time.
  Result<std::vector<std::string>> session_uuids() const override;
  Result<SessionInfo> session(const std::string& uuid = "") const override;
  Result<std::vector<PlannedScreen>> plan(const std::string& uuid = "") const override;
  Result<std::vector<AttemptRecord>> attempts(const std::string& uuid = "") const override;
  Result<std::vector<EventRecord>> events(const std::string& uuid = "") const override;
  Result<std::string> stimulus_size(const std::string& uuid = "") const override;
  Result<std::vector<CheckRecord>> checks(const std::string& uuid = "") const override;

 private:
  PgSessionDb(PgConnection conn, int version) : conn_(std::move(conn)), version_(version) {}
  Result<std::string> resolve_uuid(const std::string& uuid) const;
  Status writable(const std::string& where) const;
  // One statement on the handle's session; `where` names it in errors. A
  // connection lost before it (the server restarted) is made again, with the
  // participant's lock taken again, and the statement sent once more.
  Status write(const char* sql, const PgParams& params, const std::string& where);
  // Takes the participant's advisory lock on this connection; false when another holds it.
  Result<bool> lock_participant() const;
  PgConnection conn_;
  int version_ = 0;
  std::string participant_;   // claimed (writers only)
  std::string session_uuid_;  // written to (writers only)
};

}  // namespace plm::schema
