#pragma once
// The session database: one SQLite file per session (schema in
// schema/migrations/*.sql, compiled in; version in PRAGMA user_version; WAL;
// foreign keys on; one transaction per attempt). All SQL lives in schema/.
#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "stimuli/result.h"

struct sqlite3;

namespace plm::schema {

// The newest schema version this build writes and reads.
int latest_schema_version();

enum class SessionStatus { running, completed, aborted, crashed };
const char* to_string(SessionStatus s);

struct SessionInfo {
  std::string uuid;
  std::string participant;
  std::string demographics_json;  // "" when none
  std::string started_at;         // ISO 8601 UTC
  std::string ended_at;           // "" while running
  SessionStatus status = SessionStatus::running;
  long long seed = 0;
  std::string design;             // "random" | "balanced"
  std::string config_json;
  std::string mode;               // "window" | "headless" | "replay"
  std::string observer_json;      // "" for a person
  std::string software_version;
  std::string gl_vendor, gl_renderer;  // "" when headless
  int screen_width = 0, screen_height = 0;
  double refresh_hz = 0.0;
  std::string stimulus_set_name;
  std::string stimulus_set_hash;
  std::string walkers_json;       // JSON array of walker metadata
  // Counterbalancing across participants (schema version 3; see
  // experiment/counterbalance.h): all unset when the session was not counterbalanced.
  std::optional<int> participant_index;  // 0-based, in the study's participant list or count
  std::string counterbalancing;          // the scheme ("latin_square"); "" = none
  std::optional<long long> study_seed;   // the seed every plan of the study derives from
  std::optional<long long> plan_seed;    // derived: the seed the participant's group's screens came from
  std::optional<int> position_rotation;  // Latin-square row: position p of the group's plan shown at (p + r) mod 4
  // Read only (not a column): the distinct attempt.responder values of its
  // attempts, sorted ("person", "replay", "simulated"); empty before any attempt.
  std::vector<std::string> responders;
};

// Screen positions, in this order everywhere.
enum Position { top_left = 0, top_right = 1, bottom_left = 2, bottom_right = 3 };

struct PlannedScreen {
  int slot = 0;
  bool practice = false;
  std::array<std::string, 4> walkers;  // by Position
  std::array<double, 4> phases{};      // start phase, fraction of a cycle in [0,1)
};

enum class Outcome { answered, timeout, aborted };
const char* to_string(Outcome o);

struct AttemptRecord {
  bool practice = false;
  int trial = 0;     // 1-based
  int attempt = 0;   // 1-based within the trial
  int slot = 0;
  std::array<std::string, 4> walkers;
  std::array<double, 4> phases{};
  Outcome outcome = Outcome::answered;
  std::string chosen_1, chosen_2;             // walker ids, answered only
  std::optional<double> onset_s;              // session clock
  std::optional<double> first_click_s;        // from onset
  std::optional<double> second_click_s;       // from onset
  std::string input_method;                   // "mouse" | "keyboard" | "simulated" | ""
  std::string responder;                      // who answered: "person" | "simulated" | "replay" ("" = unknown)
  int frames_drawn = 0, frames_dropped = 0;
  std::optional<double> longest_frame_s;
  std::string ended_at;                       // ISO 8601 UTC
};

struct EventRecord {
  double t_s = 0;
  std::string at, kind, detail;
};

// One row of the pre-session check (experiment/system_check.h) as stored at
// the start of a session (schema version 4, table session_check).
struct CheckRecord {
  std::string at;                // ISO 8601 UTC of the measurement
  std::string name, measured;    // e.g. "refresh_rate", "59.94 Hz over 2.0 s (...)"
  std::optional<double> value;   // the measured number, in `unit`
  std::string unit;
  std::string threshold;
  std::string result;            // "pass" | "fail" | "n/a"
};

// ISO 8601 UTC "now", e.g. 2026-12-13T10:31:02.123Z
std::string utc_now_iso8601();
// A random RFC 4122 version-4 UUID.
std::string new_uuid();

class SessionDb {
 public:
  // Creates a new database at `path` (refuses an existing file), applies the
  // migrations, writes the session row and the whole plan in one transaction.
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

  SessionDb(SessionDb&&) noexcept;
  SessionDb& operator=(SessionDb&&) noexcept;
  ~SessionDb();

  const std::string& path() const { return path_; }
  int schema_version() const;

  // Each write is its own transaction, committed before returning and then
  // checkpointed into the file, so that the file alone holds it at rest.
  Status append_attempt(const AttemptRecord& a);
  Status append_event(const EventRecord& e);
  Status set_status(SessionStatus status, const std::string& ended_at);
  // Records the display once the window is up (vendor/renderer "" headless).
  Status set_display(const std::string& gl_vendor, const std::string& gl_renderer,
                     int screen_width, int screen_height, double refresh_hz);
  // Records the participant's demographic answers (a JSON object, as
  // experiment/demographics.h makes it; "" stores NULL), e.g. once the
  // in-window form is filled in after the session was created.
  Status set_demographics(const std::string& demographics_json);
  // Records the stimulus size of this start (a JSON object, as
  // experiment/visual_angle.h makes it; schema version 4). A resumed session
  // overwrites it, as the display columns.
  Status set_stimulus_size(const std::string& stimulus_size_json);
  // Appends the rows of one pre-session check, in one transaction.
  Status append_checks(const std::vector<CheckRecord>& rows);
  // The session this handle writes to (create / open_for_append); "" for
  // read-only or merged handles.
  const std::string& session_uuid() const { return session_uuid_; }

  // Readers. `uuid` selects one session of a merged file; "" means the only
  // session (an error when the file holds none or several).
  Result<SessionInfo> session(const std::string& uuid = "") const;
  Result<std::vector<PlannedScreen>> plan(const std::string& uuid = "") const;
  // Ordered by practice, trial, attempt.
  Result<std::vector<AttemptRecord>> attempts(const std::string& uuid = "") const;
  Result<std::vector<EventRecord>> events(const std::string& uuid = "") const;
  // The session's stimulus_size JSON ("" when none was recorded) and its
  // check rows in the order they were stored.
  Result<std::string> stimulus_size(const std::string& uuid = "") const;
  Result<std::vector<CheckRecord>> checks(const std::string& uuid = "") const;

  // Copies every session here (session, plan, attempts, events) into `target`,
  // which must be an open writable database of the same schema version.
  Status copy_into(SessionDb& target) const;
  // An empty database with the current schema (no session yet), for merging.
  static Result<SessionDb> create_empty(const std::string& path);
  // Every session uuid in this database (a merged file holds many).
  Result<std::vector<std::string>> session_uuids() const;

  sqlite3* handle() const { return db_; }

 private:
  SessionDb(sqlite3* db, std::string path) : db_(db), path_(std::move(path)) {}
  Result<std::string> resolve_uuid(const std::string& uuid) const;
  Status update_status(SessionStatus status, const std::string& ended_at);
  // Closes and deletes the file being created (and its -wal/-shm); returns `e`.
  InputError close_and_remove(InputError e);
  sqlite3* db_ = nullptr;
  std::string path_;
  std::string session_uuid_;
};

}  // namespace plm::schema
