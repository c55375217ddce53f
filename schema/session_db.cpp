// The session database on SQLite: migrations, validation, one transaction per
// write, readers for analysis and merging.
#include "schema/session_db.h"

#include <sqlite3.h>

#include <unistd.h>

#include <cctype>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <random>

#include "schema/migrations.inc.h"

namespace plm::schema {
namespace {

using generated::kMigrations;

// A prepared statement that finalizes itself.
class Stmt {
 public:
  Stmt(sqlite3* db, const char* sql) {
    rc_ = sqlite3_prepare_v2(db, sql, -1, &st_, nullptr);
  }
  // A statement of a StatementCache (or nullptr when it could not be
  // prepared): reset and unbound afterwards, not finalized.
  explicit Stmt(sqlite3_stmt* kept) : st_(kept), rc_(kept ? SQLITE_OK : SQLITE_ERROR), kept_(true) {}
  ~Stmt() {
    if (!kept_) {
      sqlite3_finalize(st_);
    } else if (st_) {
      sqlite3_reset(st_);
      sqlite3_clear_bindings(st_);
    }
  }
  Stmt(const Stmt&) = delete;
  Stmt& operator=(const Stmt&) = delete;

  bool ok() const { return rc_ == SQLITE_OK; }
  int prepare_rc() const { return rc_; }
  sqlite3_stmt* get() const { return st_; }

  void bind(int i, const std::string& s) { sqlite3_bind_text(st_, i, s.c_str(), int(s.size()), SQLITE_TRANSIENT); }
  // Empty strings are stored as NULL (optional text columns).
  void bind_or_null(int i, const std::string& s) {
    if (s.empty()) sqlite3_bind_null(st_, i); else bind(i, s);
  }
  void bind(int i, long long v) { sqlite3_bind_int64(st_, i, v); }
  void bind(int i, int v) { sqlite3_bind_int(st_, i, v); }
  void bind(int i, double v) { sqlite3_bind_double(st_, i, v); }
  void bind(int i, const std::optional<double>& v) {
    if (v) sqlite3_bind_double(st_, i, *v); else sqlite3_bind_null(st_, i);
  }
  void bind(int i, const std::optional<long long>& v) {
    if (v) sqlite3_bind_int64(st_, i, *v); else sqlite3_bind_null(st_, i);
  }
  void bind(int i, const std::optional<int>& v) {
    if (v) sqlite3_bind_int(st_, i, *v); else sqlite3_bind_null(st_, i);
  }
  int step() { return sqlite3_step(st_); }

  std::string text(int c) const {
    const unsigned char* t = sqlite3_column_text(st_, c);
    return t ? std::string(reinterpret_cast<const char*>(t), size_t(sqlite3_column_bytes(st_, c))) : std::string();
  }
  long long int64(int c) const { return sqlite3_column_int64(st_, c); }
  double real(int c) const { return sqlite3_column_double(st_, c); }
  bool is_null(int c) const { return sqlite3_column_type(st_, c) == SQLITE_NULL; }
  std::optional<double> opt_real(int c) const {
    return is_null(c) ? std::nullopt : std::optional<double>(real(c));
  }
  std::optional<long long> opt_int64(int c) const {
    return is_null(c) ? std::nullopt : std::optional<long long>(int64(c));
  }
  std::optional<int> opt_int(int c) const { return is_null(c) ? std::nullopt : std::optional<int>(int(int64(c))); }

 private:
  sqlite3_stmt* st_ = nullptr;
  int rc_ = SQLITE_OK;
  bool kept_ = false;
};

InputError sql_error(const std::string& path, const std::string& where, sqlite3* db) {
  int code = db ? sqlite3_errcode(db) : SQLITE_ERROR;
  std::string msg = db ? sqlite3_errmsg(db) : "cannot open";
  // SQLite's wording for the two common user mistakes, made plain.
  if (code == SQLITE_NOTADB) msg = "not an SQLite database (" + msg + ")";
  if (code == SQLITE_CORRUPT) msg = "database is corrupt (" + msg + ")";
  return InputError{path, where, msg};
}

Status exec(sqlite3* db, const std::string& path, const std::string& where, const char* sql) {
  char* err = nullptr;
  if (sqlite3_exec(db, sql, nullptr, nullptr, &err) != SQLITE_OK) {
    InputError e = sql_error(path, where, db);
    sqlite3_free(err);
    return e;
  }
  return Ok{};
}

}  // namespace

// Prepared statements kept for a connection's life, by SQL text (string
// literals, keyed by address). The per-trial writes run the same few
// statements every trial; preparing them each time was about a fifth of a
// short headless session. Finalized before the connection closes.
class StatementCache {
 public:
  explicit StatementCache(sqlite3* db) : db_(db) {}
  ~StatementCache() {
    for (auto& [sql, st] : kept_) sqlite3_finalize(st);
  }
  StatementCache(const StatementCache&) = delete;
  StatementCache& operator=(const StatementCache&) = delete;
  // The statement for `sql`, prepared on first use; nullptr if it cannot be.
  sqlite3_stmt* get(const char* sql) {
    for (auto& [k, st] : kept_)
      if (k == sql) return st;
    sqlite3_stmt* st = nullptr;
    if (sqlite3_prepare_v2(db_, sql, -1, &st, nullptr) != SQLITE_OK) {
      sqlite3_finalize(st);
      return nullptr;
    }
    kept_.emplace_back(sql, st);
    return st;
  }

 private:
  sqlite3* db_;
  std::vector<std::pair<const char*, sqlite3_stmt*>> kept_;
};

namespace {

// `sql` run once: from `cache` when given, else prepared for this call.
Status exec(sqlite3* db, const std::string& path, const std::string& where, const char* sql, StatementCache* cache) {
  if (!cache) return exec(db, path, where, sql);
  Stmt st(cache->get(sql));
  if (!st.ok() || st.step() != SQLITE_DONE) return sql_error(path, where, db);
  return Ok{};
}

// Runs `body` inside BEGIN IMMEDIATE ... COMMIT; rolls back on failure.
template <class F>
Status in_transaction(sqlite3* db, const std::string& path, const std::string& where, F&& body,
                      StatementCache* cache = nullptr) {
  if (auto s = exec(db, path, where, "BEGIN IMMEDIATE", cache); !s) return s;
  Status s = body();
  if (!s) {
    sqlite3_exec(db, "ROLLBACK", nullptr, nullptr, nullptr);
    return s;
  }
  if (auto c = exec(db, path, where, "COMMIT", cache); !c) {
    sqlite3_exec(db, "ROLLBACK", nullptr, nullptr, nullptr);
    return c;
  }
  return Ok{};
}

Result<int> read_user_version(sqlite3* db, const std::string& path) {
  Stmt st(db, "PRAGMA user_version");
  if (!st.ok()) return sql_error(path, "", db);
  int rc = st.step();
  if (rc != SQLITE_ROW) return sql_error(path, "", db);
  return int(st.int64(0));
}

Status set_pragmas(sqlite3* db, const std::string& path, bool writable) {
  sqlite3_busy_timeout(db, 5000);
  if (auto s = exec(db, path, "", "PRAGMA foreign_keys=ON"); !s) return s;
  if (!writable) return Ok{};
  // WAL: readers never block the writer; synchronous=FULL: a committed
  // attempt survives a power cut, not just a process kill.
  Stmt wal(db, "PRAGMA journal_mode=WAL");
  if (!wal.ok() || wal.step() != SQLITE_ROW) return sql_error(path, "", db);
  if (wal.text(0) != "wal") return InputError{path, "", "cannot switch to WAL journal mode (got " + wal.text(0) + ")"};
  return exec(db, path, "", "PRAGMA synchronous=FULL");
}

// Runs migration m and bumps user_version to it, in the caller's transaction.
Status apply_migration(sqlite3* db, const std::string& path, const generated::Migration& m) {
  if (auto e = exec(db, path, std::string("migration ") + m.name, m.sql); !e) return e;
  std::string bump = "PRAGMA user_version=" + std::to_string(m.version);
  return exec(db, path, std::string("migration ") + m.name, bump.c_str());
}

// Applies every migration newer than the database's user_version, each in its
// own transaction together with the version bump (an existing file is left
// at a version it had or a later one, whatever happens).
Status migrate(sqlite3* db, const std::string& path) {
  auto v = read_user_version(db, path);
  if (!v) return v.error();
  for (const auto& m : kMigrations) {
    if (m.version <= *v) continue;
    Status s = in_transaction(db, path, std::string("migration ") + m.name,
                              [&]() -> Status { return apply_migration(db, path, m); });
    if (!s) return s;
  }
  return Ok{};
}

// A new file: every migration in the caller's transaction (one commit, and
// a file that fails is removed anyway).
Status apply_all_migrations(sqlite3* db, const std::string& path) {
  for (const auto& m : kMigrations)
    if (auto s = apply_migration(db, path, m); !s) return s;
  return Ok{};
}

// Opens `target` (a path or a file: URI); errors name `name` (default: target).
Result<sqlite3*> open_raw(const std::string& target, int flags, const std::string& name = "") {
  sqlite3* db = nullptr;
  int rc = sqlite3_open_v2(target.c_str(), &db, flags | SQLITE_OPEN_FULLMUTEX, nullptr);
  if (rc != SQLITE_OK) {
    InputError e{name.empty() ? target : name, "",
                 std::string("cannot open database: ") + (db ? sqlite3_errmsg(db) : sqlite3_errstr(rc))};
    sqlite3_close(db);
    return e;
  }
  sqlite3_extended_result_codes(db, 0);
  return db;
}

// ---- reading without writing beside the file ----

namespace fs = std::filesystem;

// A file: URI of the absolute path (empty authority, reserved bytes
// percent-escaped) so that '?', '#' or '%' in a path cannot become parameters.
std::string file_uri(const std::string& path, const char* query) {
  std::error_code ec;
  const std::string abs = fs::absolute(path, ec).string();
  std::string u = "file://";
  for (unsigned char c : ec ? path : abs) {
    if (std::isalnum(c) || std::strchr("/-._~", c)) {
      u += char(c);
    } else {
      char b[4];
      std::snprintf(b, sizeof b, "%%%02X", c);
      u += b;
    }
  }
  return u + "?" + query;
}

bool folder_writable(const std::string& path) {
  std::error_code ec;
  fs::path dir = fs::absolute(path, ec).parent_path();
  return !ec && ::access(dir.c_str(), W_OK) == 0;
}

std::uintmax_t size_or_zero(const std::string& path) {
  std::error_code ec;
  const auto n = fs::file_size(path, ec);
  return ec ? 0 : n;
}

using ReadAccess = SessionDb::ReadAccess;

// A WAL writer keeps -wal and -shm while connected and removes them on a clean
// close, so without them the file alone holds every commit.
ReadAccess choose_access(const std::string& path) {
  std::error_code ec;
  const bool wal = fs::exists(path + "-wal", ec), shm = fs::exists(path + "-shm", ec);
  if (!wal && !shm) return ReadAccess::immutable;
  if (folder_writable(path)) return ReadAccess::shared;
  // Read-only folder (no -shm can be made): an empty -wal holds nothing.
  return size_or_zero(path + "-wal") > 0 ? ReadAccess::snapshot : ReadAccess::immutable;
}

// An in-memory copy of the database at `disk` (opened writable, so SQLite
// replays its -wal); errors name `name`.
Result<sqlite3*> read_into_memory(const std::string& disk, const std::string& name) {
  auto src = open_raw(disk, SQLITE_OPEN_READWRITE, name);
  if (!src) return src.error();
  auto mem = open_raw(":memory:", SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, name);
  Result<sqlite3*> out = mem;
  if (mem) {
    sqlite3_backup* b = sqlite3_backup_init(*mem, "main", *src, "main");
    if (b) sqlite3_backup_step(b, -1);
    if (!b || sqlite3_backup_finish(b) != SQLITE_OK) {
      out = sql_error(name, "reading the -wal", *mem);  // backup errors are on the destination
      sqlite3_close(*mem);
    }
  }
  sqlite3_close(*src);
  return out;
}

// The file and its -wal copied to a private folder and read from there into
// memory (the WAL holds commits not yet in the file); the folder is removed.
Result<sqlite3*> open_snapshot(const std::string& path) {
  const fs::path dir = fs::temp_directory_path() / ("plm-read-" + new_uuid());
  const fs::path copy = dir / "session.sqlite";
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (!ec) fs::copy_file(path, copy, ec);
  if (!ec && fs::exists(path + "-wal", ec)) fs::copy_file(path + "-wal", copy.string() + "-wal", ec);
  Result<sqlite3*> out =
      ec ? Result<sqlite3*>(InputError{path + "-wal", "", "holds attempts not yet in the database, and copying both "
                                                          "to read them failed (" + ec.message() + ")"})
         : read_into_memory(copy.string(), path);
  fs::remove_all(dir, ec);
  return out;
}

Result<sqlite3*> open_for_reading(const std::string& path, ReadAccess access) {
  if (access == ReadAccess::snapshot) return open_snapshot(path);
  const char* query = access == ReadAccess::immutable ? "mode=ro&immutable=1" : "mode=ro";
  return open_raw(file_uri(path, query), SQLITE_OPEN_READONLY | SQLITE_OPEN_URI, path);
}

// Copies the WAL's commits into the file so that the file alone (what a lab
// copies) holds every committed attempt. PASSIVE: never waits for readers;
// what it cannot copy now, the next checkpoint does. Failures keep the WAL
// intact, so they are not errors of the write that preceded them.
void checkpoint(sqlite3* db) {
  sqlite3_wal_checkpoint_v2(db, nullptr, SQLITE_CHECKPOINT_PASSIVE, nullptr, nullptr);
}

// True when the file's header says WAL mode (bytes 18-19 are 2) but no -wal
// lies beside it: commits not yet checkpointed would be in that missing file.
bool wal_missing(const std::string& path) {
  std::error_code ec;
  if (fs::exists(path + "-wal", ec)) return false;
  unsigned char header[20] = {};
  FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return false;
  const size_t n = std::fread(header, 1, sizeof header, f);
  std::fclose(f);
  return n == sizeof header && header[18] == 2 && header[19] == 2;
}

// The checks shared by every opener of an existing file: it is SQLite, it is
// intact, it is a plm session database of a version this build knows.
Result<int> validate(sqlite3* db, const std::string& path) {
  auto v = read_user_version(db, path);
  if (!v) return v.error();
  {
    Stmt st(db, "PRAGMA integrity_check");
    if (!st.ok()) return sql_error(path, "integrity check", db);
    int rc = st.step();
    if (rc != SQLITE_ROW) return sql_error(path, "integrity check", db);
    std::string first = st.text(0);
    if (first != "ok") return InputError{path, "integrity check", "database is corrupt (" + first + ")"};
  }
  if (*v == 0 && wal_missing(path))
    return InputError{path, "", "not a plm session database on its own (schema version 0, no tables): it was not "
                                "closed cleanly and its data is in " + fs::path(path).filename().string() +
                                "-wal, which is missing; copy that file beside it"};
  if (*v == 0) return InputError{path, "", "not a plm session database (schema version 0, no tables)"};
  if (*v > latest_schema_version())
    return InputError{path, "", "schema version " + std::to_string(*v) + " is newer than this build (" +
                                    std::to_string(latest_schema_version()) + ")"};
  return *v;
}

Status insert_session(sqlite3* db, const std::string& path, const SessionInfo& i) {
  Stmt st(db,
          "INSERT INTO session (uuid, participant, demographics, started_at, ended_at, status, seed, design,"
          " config, mode, observer, software_version, gl_vendor, gl_renderer, screen_width, screen_height,"
          " refresh_hz, stimulus_set_name, stimulus_set_hash, walkers, participant_index, counterbalancing,"
          " study_seed, plan_seed, position_rotation)"
          " VALUES (?1,?2,?3,?4,?5,?6,?7,?8,?9,?10,?11,?12,?13,?14,?15,?16,?17,?18,?19,?20,?21,?22,?23,?24,?25)");
  if (!st.ok()) return sql_error(path, "session", db);
  st.bind(1, i.uuid);
  st.bind(2, i.participant);
  st.bind_or_null(3, i.demographics_json);
  st.bind(4, i.started_at.empty() ? utc_now_iso8601() : i.started_at);
  st.bind_or_null(5, i.ended_at);
  st.bind(6, std::string(to_string(i.status)));
  st.bind(7, i.seed);
  st.bind(8, i.design);
  st.bind(9, i.config_json);
  st.bind(10, i.mode);
  st.bind_or_null(11, i.observer_json);
  st.bind(12, i.software_version);
  st.bind_or_null(13, i.gl_vendor);
  st.bind_or_null(14, i.gl_renderer);
  if (i.screen_width > 0) st.bind(15, i.screen_width); else sqlite3_bind_null(st.get(), 15);
  if (i.screen_height > 0) st.bind(16, i.screen_height); else sqlite3_bind_null(st.get(), 16);
  if (i.refresh_hz > 0) st.bind(17, i.refresh_hz); else sqlite3_bind_null(st.get(), 17);
  st.bind(18, i.stimulus_set_name);
  st.bind(19, i.stimulus_set_hash);
  st.bind(20, i.walkers_json.empty() ? std::string("[]") : i.walkers_json);
  st.bind(21, i.participant_index);
  st.bind_or_null(22, i.counterbalancing);
  st.bind(23, i.study_seed);
  st.bind(24, i.plan_seed);
  st.bind(25, i.position_rotation);
  if (st.step() != SQLITE_DONE) return sql_error(path, "session " + i.uuid, db);
  return Ok{};
}

Status insert_plan(sqlite3* db, const std::string& path, const std::string& uuid,
                   const std::vector<PlannedScreen>& plan) {
  Stmt st(db,
          "INSERT INTO plan (session_uuid, slot, practice, top_left, top_right, bottom_left, bottom_right,"
          " phase_top_left, phase_top_right, phase_bottom_left, phase_bottom_right)"
          " VALUES (?1,?2,?3,?4,?5,?6,?7,?8,?9,?10,?11)");
  if (!st.ok()) return sql_error(path, "plan", db);
  for (const auto& p : plan) {
    sqlite3_reset(st.get());
    st.bind(1, uuid);
    st.bind(2, p.slot);
    st.bind(3, p.practice ? 1 : 0);
    for (int k = 0; k < 4; ++k) st.bind(4 + k, p.walkers[k]);
    for (int k = 0; k < 4; ++k) st.bind(8 + k, p.phases[k]);
    if (st.step() != SQLITE_DONE)
      return sql_error(path, std::string("plan ") + (p.practice ? "practice " : "") + "slot " + std::to_string(p.slot), db);
  }
  return Ok{};
}

constexpr const char* kInsertAttempt =
    "INSERT INTO attempt (session_uuid, practice, trial, attempt, slot, top_left, top_right, bottom_left,"
    " bottom_right, phase_top_left, phase_top_right, phase_bottom_left, phase_bottom_right, outcome,"
    " chosen_1, chosen_2, onset_s, first_click_s, second_click_s, input_method, frames_drawn,"
    " frames_dropped, longest_frame_s, ended_at, responder)"
    " VALUES (?1,?2,?3,?4,?5,?6,?7,?8,?9,?10,?11,?12,?13,?14,?15,?16,?17,?18,?19,?20,?21,?22,?23,?24,?25)";
constexpr const char* kInsertEvent = "INSERT INTO event (session_uuid, t_s, at, kind, detail) VALUES (?1,?2,?3,?4,?5)";

Status insert_attempt(sqlite3* db, const std::string& path, const std::string& uuid, const AttemptRecord& a,
                      StatementCache* cache = nullptr) {
  Stmt st = cache ? Stmt(cache->get(kInsertAttempt)) : Stmt(db, kInsertAttempt);
  std::string where = std::string("attempt ") + (a.practice ? "practice " : "") + "trial " +
                      std::to_string(a.trial) + " attempt " + std::to_string(a.attempt);
  if (!st.ok()) return sql_error(path, where, db);
  st.bind(1, uuid);
  st.bind(2, a.practice ? 1 : 0);
  st.bind(3, a.trial);
  st.bind(4, a.attempt);
  st.bind(5, a.slot);
  for (int k = 0; k < 4; ++k) st.bind(6 + k, a.walkers[k]);
  for (int k = 0; k < 4; ++k) st.bind(10 + k, a.phases[k]);
  st.bind(14, std::string(to_string(a.outcome)));
  st.bind_or_null(15, a.chosen_1);
  st.bind_or_null(16, a.chosen_2);
  st.bind(17, a.onset_s);
  st.bind(18, a.first_click_s);
  st.bind(19, a.second_click_s);
  st.bind_or_null(20, a.input_method);
  st.bind(21, a.frames_drawn);
  st.bind(22, a.frames_dropped);
  st.bind(23, a.longest_frame_s);
  st.bind(24, a.ended_at.empty() ? utc_now_iso8601() : a.ended_at);
  st.bind_or_null(25, a.responder);
  if (st.step() != SQLITE_DONE) return sql_error(path, where, db);
  return Ok{};
}

Status insert_event(sqlite3* db, const std::string& path, const std::string& uuid, const EventRecord& e,
                    StatementCache* cache = nullptr) {
  Stmt st = cache ? Stmt(cache->get(kInsertEvent)) : Stmt(db, kInsertEvent);
  if (!st.ok()) return sql_error(path, "event", db);
  st.bind(1, uuid);
  st.bind(2, e.t_s);
  st.bind(3, e.at.empty() ? utc_now_iso8601() : e.at);
  st.bind(4, e.kind);
  st.bind_or_null(5, e.detail);
  if (st.step() != SQLITE_DONE) return sql_error(path, "event " + e.kind, db);
  return Ok{};
}

// Schema version 4: the pre-session check's rows and the stimulus size.
Status insert_check(sqlite3* db, const std::string& path, const std::string& uuid, const CheckRecord& c) {
  Stmt st(db,
          "INSERT INTO session_check (session_uuid, at, name, measured, value, unit, threshold, result)"
          " VALUES (?1,?2,?3,?4,?5,?6,?7,?8)");
  if (!st.ok()) return sql_error(path, "session_check", db);
  st.bind(1, uuid);
  st.bind(2, c.at.empty() ? utc_now_iso8601() : c.at);
  st.bind(3, c.name);
  st.bind(4, c.measured);
  st.bind(5, c.value);
  st.bind_or_null(6, c.unit);
  st.bind_or_null(7, c.threshold);
  st.bind(8, c.result);
  if (st.step() != SQLITE_DONE) return sql_error(path, "session_check " + c.name, db);
  return Ok{};
}

Status update_stimulus_size(sqlite3* db, const std::string& path, const std::string& uuid, const std::string& json) {
  Stmt st(db, "UPDATE session SET stimulus_size = ?1 WHERE uuid = ?2");
  if (!st.ok()) return sql_error(path, "session stimulus_size", db);
  st.bind_or_null(1, json);
  st.bind(2, uuid);
  if (st.step() != SQLITE_DONE) return sql_error(path, "session stimulus_size", db);
  return Ok{};
}

}  // namespace

int latest_schema_version() {
  return kMigrations[std::size(kMigrations) - 1].version;
}

const char* to_string(SessionStatus s) {
  switch (s) {
    case SessionStatus::running: return "running";
    case SessionStatus::completed: return "completed";
    case SessionStatus::aborted: return "aborted";
    case SessionStatus::crashed: return "crashed";
  }
  return "running";
}

const char* to_string(Outcome o) {
  switch (o) {
    case Outcome::answered: return "answered";
    case Outcome::timeout: return "timeout";
    case Outcome::aborted: return "aborted";
  }
  return "answered";
}

std::string utc_now_iso8601() {
  using namespace std::chrono;
  auto now = system_clock::now();
  std::time_t t = system_clock::to_time_t(now);
  int ms = int(duration_cast<milliseconds>(now.time_since_epoch()).count() % 1000);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[96];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900, tm.tm_mon + 1,
                tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, ms);
  return buf;
}

std::string new_uuid() {
  // Version-4 UUIDs from the OS entropy source; not reproducible on purpose.
  std::random_device rd;
  unsigned char b[16];
  for (int i = 0; i < 16; i += 4) {
    unsigned int r = rd();
    for (int k = 0; k < 4; ++k) b[i + k] = static_cast<unsigned char>(r >> (8 * k));
  }
  b[6] = static_cast<unsigned char>((b[6] & 0x0F) | 0x40);
  b[8] = static_cast<unsigned char>((b[8] & 0x3F) | 0x80);
  char buf[37];
  std::snprintf(buf, sizeof buf, "%02x%02x%02x%02x-%02x%02x-%02x%02x-%02x%02x-%02x%02x%02x%02x%02x%02x", b[0],
                b[1], b[2], b[3], b[4], b[5], b[6], b[7], b[8], b[9], b[10], b[11], b[12], b[13], b[14], b[15]);
  return buf;
}

// ---- opening ----

Result<SessionDb> SessionDb::create_empty(const std::string& path) {
  return create_filled(path, [](sqlite3*) -> Status { return Ok{}; });
}

Result<SessionDb> SessionDb::create_filled(const std::string& path, const std::function<Status(sqlite3*)>& fill) {
  std::error_code ec;
  if (std::filesystem::exists(path, ec))
    return InputError{path, "", "file already exists; a new session database needs a new file"};
  auto raw = open_raw(path, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
  if (!raw) return raw.error();
  SessionDb db(*raw, path);
  Status s = set_pragmas(db.db_, path, true);
  // Two commits (two fsyncs; one per migration took 9 ms on a disk here): the
  // schema, then what fills it, each checkpointed so that the -wal never
  // holds more than one of them (a nearly full disk still takes the start).
  if (s) s = in_transaction(db.db_, path, "", [&]() -> Status { return apply_all_migrations(db.db_, path); });
  if (s) checkpoint(db.db_);
  if (s) s = in_transaction(db.db_, path, "", [&]() -> Status { return fill(db.db_); });
  if (!s) return db.close_and_remove(s.error());
  checkpoint(db.db_);
  return db;
}

InputError SessionDb::close_and_remove(InputError e) {
  // A file this call created and could not complete holds nothing: it must
  // not be left to block the next attempt.
  forget_statements();
  sqlite3_close_v2(db_);
  db_ = nullptr;
  std::error_code ec;
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(path_ + suffix, ec);
  return e;
}

Result<SessionDb> SessionDb::create(const std::string& path, const SessionInfo& info,
                                    const std::vector<PlannedScreen>& plan) {
  if (info.uuid.empty()) return InputError{path, "session", "uuid is empty"};
  auto db = create_filled(path, [&](sqlite3* raw) -> Status {
    if (auto a = insert_session(raw, path, info); !a) return a;
    return insert_plan(raw, path, info.uuid, plan);
  });
  if (!db) return db;
  db->session_uuid_ = info.uuid;
  return db;
}

Result<SessionDb> SessionDb::open_for_append(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return InputError{path, "", "no such session database"};
  auto raw = open_raw(path, SQLITE_OPEN_READWRITE);
  if (!raw) return raw.error();
  SessionDb db(*raw, path);
  auto v = validate(db.db_, path);
  if (!v) return v.error();
  if (auto s = set_pragmas(db.db_, path, true); !s) return s.error();
  // The file will be written by this build, so bring it to the current schema.
  if (auto s = migrate(db.db_, path); !s) return s.error();
  // A crashed session's commits may still be in its -wal: into the file now.
  checkpoint(db.db_);
  auto uuid = db.resolve_uuid("");
  if (!uuid) return uuid.error();
  db.session_uuid_ = *uuid;
  return db;
}

Result<SessionDb> SessionDb::open_read_only(const std::string& path, ReadAccess access) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return InputError{path, "", "no such session database"};
  if (access == ReadAccess::automatic) access = choose_access(path);
  auto raw = open_for_reading(path, access);
  if (!raw) return raw.error();
  SessionDb db(*raw, path);
  auto v = validate(db.db_, path);
  if (!v) return v.error();
  if (auto s = set_pragmas(db.db_, path, false); !s) return s.error();
  if (*v == latest_schema_version()) return db;
  // A snapshot is already a private copy in memory: migrate it in place.
  if (access == ReadAccess::snapshot) {
    if (auto s = migrate(db.db_, path); !s) return s.error();
    return db;
  }
  // An older file: copy it into memory and migrate the copy, never the file.
  auto mem = open_raw(":memory:", SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
  if (!mem) return mem.error();
  SessionDb copy(*mem, path);
  sqlite3_backup* b = sqlite3_backup_init(copy.db_, "main", db.db_, "main");
  if (!b) return sql_error(path, "in-memory migration", copy.db_);
  sqlite3_backup_step(b, -1);
  if (sqlite3_backup_finish(b) != SQLITE_OK) return sql_error(path, "in-memory migration", copy.db_);
  if (auto s = set_pragmas(copy.db_, path, false); !s) return s.error();
  if (auto s = migrate(copy.db_, path); !s) return s.error();
  return copy;
}

SessionDb SessionDb::on_engine(std::unique_ptr<SessionStorage> engine) {
  SessionDb db(nullptr, engine->name());
  db.engine_ = std::move(engine);
  return db;
}

SessionDb::SessionDb(SessionDb&& o) noexcept
    : db_(o.db_),
      path_(std::move(o.path_)),
      session_uuid_(std::move(o.session_uuid_)),
      engine_(std::move(o.engine_)),
      statements_(std::move(o.statements_)) {
  o.db_ = nullptr;
}

SessionDb& SessionDb::operator=(SessionDb&& o) noexcept {
  if (this != &o) {
    forget_statements();
    if (db_) sqlite3_close_v2(db_);
    db_ = o.db_;
    path_ = std::move(o.path_);
    session_uuid_ = std::move(o.session_uuid_);
    engine_ = std::move(o.engine_);
    statements_ = std::move(o.statements_);
    o.db_ = nullptr;
  }
  return *this;
}

SessionDb::~SessionDb() {
  forget_statements();
  if (db_) sqlite3_close_v2(db_);
}

void SessionDb::ForgetStatements::operator()(StatementCache* c) const { delete c; }

void SessionDb::forget_statements() { statements_.reset(); }

int SessionDb::schema_version() const {
  if (engine_) return engine_->schema_version();
  auto v = read_user_version(db_, path_);
  return v ? *v : 0;
}

// ---- writers ----

Status SessionDb::append_attempt(const AttemptRecord& a) {
  if (engine_) return engine_->append_attempt(a);
  if (session_uuid_.empty()) return InputError{path_, "attempt", "database not opened for a session"};
  if (!statements_) statements_.reset(new StatementCache(db_));
  StatementCache* cache = statements_.get();
  Status s = in_transaction(
      db_, path_, "attempt", [&] { return insert_attempt(db_, path_, session_uuid_, a, cache); }, cache);
  if (s) checkpoint(db_);
  return s;
}

Status SessionDb::append_event(const EventRecord& e) {
  if (engine_) return engine_->append_event(e);
  if (session_uuid_.empty()) return InputError{path_, "event", "database not opened for a session"};
  if (!statements_) statements_.reset(new StatementCache(db_));
  StatementCache* cache = statements_.get();
  Status s = in_transaction(
      db_, path_, "event", [&] { return insert_event(db_, path_, session_uuid_, e, cache); }, cache);
  if (s) checkpoint(db_);
  return s;
}

Status SessionDb::set_status(SessionStatus status, const std::string& ended_at) {
  if (engine_) return engine_->set_status(status, ended_at);
  if (session_uuid_.empty()) return InputError{path_, "session", "database not opened for a session"};
  Status s = update_status(status, ended_at);
  if (s) checkpoint(db_);
  return s;
}

Status SessionDb::update_status(SessionStatus status, const std::string& ended_at) {
  return in_transaction(db_, path_, "session", [&]() -> Status {
    Stmt st(db_, "UPDATE session SET status = ?1, ended_at = ?2 WHERE uuid = ?3");
    if (!st.ok()) return sql_error(path_, "session", db_);
    st.bind(1, std::string(to_string(status)));
    st.bind_or_null(2, ended_at);
    st.bind(3, session_uuid_);
    if (st.step() != SQLITE_DONE) return sql_error(path_, "session", db_);
    return Ok{};
  });
}

Status SessionDb::set_display(const std::string& gl_vendor, const std::string& gl_renderer, int screen_width,
                              int screen_height, double refresh_hz) {
  if (engine_) return engine_->set_display(gl_vendor, gl_renderer, screen_width, screen_height, refresh_hz);
  if (session_uuid_.empty()) return InputError{path_, "session", "database not opened for a session"};
  Status s = in_transaction(db_, path_, "session", [&]() -> Status {
    Stmt st(db_,
            "UPDATE session SET gl_vendor = ?1, gl_renderer = ?2, screen_width = ?3, screen_height = ?4,"
            " refresh_hz = ?5 WHERE uuid = ?6");
    if (!st.ok()) return sql_error(path_, "session", db_);
    st.bind_or_null(1, gl_vendor);
    st.bind_or_null(2, gl_renderer);
    if (screen_width > 0) st.bind(3, screen_width); else sqlite3_bind_null(st.get(), 3);
    if (screen_height > 0) st.bind(4, screen_height); else sqlite3_bind_null(st.get(), 4);
    if (refresh_hz > 0) st.bind(5, refresh_hz); else sqlite3_bind_null(st.get(), 5);
    st.bind(6, session_uuid_);
    if (st.step() != SQLITE_DONE) return sql_error(path_, "session", db_);
    return Ok{};
  });
  if (s) checkpoint(db_);
  return s;
}

Status SessionDb::set_demographics(const std::string& demographics_json) {
  if (engine_) return engine_->set_demographics(demographics_json);
  if (session_uuid_.empty()) return InputError{path_, "session", "database not opened for a session"};
  Status s = in_transaction(db_, path_, "session demographics", [&]() -> Status {
    Stmt st(db_, "UPDATE session SET demographics = ?1 WHERE uuid = ?2");
    if (!st.ok()) return sql_error(path_, "session demographics", db_);
    st.bind_or_null(1, demographics_json);
    st.bind(2, session_uuid_);
    if (st.step() != SQLITE_DONE) return sql_error(path_, "session demographics", db_);
    return Ok{};
  });
  if (s) checkpoint(db_);
  return s;
}

Status SessionDb::set_stimulus_size(const std::string& stimulus_size_json) {
  if (engine_) return engine_->set_stimulus_size(stimulus_size_json);
  if (session_uuid_.empty()) return InputError{path_, "session", "database not opened for a session"};
  Status s = in_transaction(db_, path_, "session stimulus_size",
                            [&] { return update_stimulus_size(db_, path_, session_uuid_, stimulus_size_json); });
  if (s) checkpoint(db_);
  return s;
}

Status SessionDb::append_checks(const std::vector<CheckRecord>& rows) {
  if (engine_) return engine_->append_checks(rows);
  if (session_uuid_.empty()) return InputError{path_, "session_check", "database not opened for a session"};
  Status s = in_transaction(db_, path_, "session_check", [&]() -> Status {
    for (const auto& r : rows)
      if (auto e = insert_check(db_, path_, session_uuid_, r); !e) return e;
    return Ok{};
  });
  if (s) checkpoint(db_);
  return s;
}

// ---- readers ----

Result<std::vector<std::string>> SessionDb::session_uuids() const {
  if (engine_) return engine_->session_uuids();
  Stmt st(db_, "SELECT uuid FROM session ORDER BY started_at, uuid");
  if (!st.ok()) return sql_error(path_, "session", db_);
  std::vector<std::string> out;
  int rc;
  while ((rc = st.step()) == SQLITE_ROW) out.push_back(st.text(0));
  if (rc != SQLITE_DONE) return sql_error(path_, "session", db_);
  return out;
}

Result<std::string> SessionDb::resolve_uuid(const std::string& uuid) const {
  auto all = session_uuids();
  if (!all) return all.error();
  if (uuid.empty()) {
    if (all->empty()) return InputError{path_, "session", "the database holds no session"};
    if (all->size() > 1)
      return InputError{path_, "session", "the database holds " + std::to_string(all->size()) +
                                              " sessions; name one by uuid"};
    return all->front();
  }
  for (const auto& u : *all)
    if (u == uuid) return u;
  return InputError{path_, "session", "no session with uuid " + uuid};
}

Result<SessionInfo> SessionDb::session(const std::string& uuid) const {
  if (engine_) return engine_->session(uuid);
  auto u = resolve_uuid(uuid);
  if (!u) return u.error();
  Stmt st(db_,
          "SELECT uuid, participant, demographics, started_at, ended_at, status, seed, design, config, mode,"
          " observer, software_version, gl_vendor, gl_renderer, screen_width, screen_height, refresh_hz,"
          " stimulus_set_name, stimulus_set_hash, walkers, participant_index, counterbalancing, study_seed,"
          " plan_seed, position_rotation FROM session WHERE uuid = ?1");
  if (!st.ok()) return sql_error(path_, "session", db_);
  st.bind(1, *u);
  if (st.step() != SQLITE_ROW) return sql_error(path_, "session", db_);
  SessionInfo i;
  i.uuid = st.text(0);
  i.participant = st.text(1);
  i.demographics_json = st.text(2);
  i.started_at = st.text(3);
  i.ended_at = st.text(4);
  i.status = parse_status(st.text(5));
  i.seed = st.int64(6);
  i.design = st.text(7);
  i.config_json = st.text(8);
  i.mode = st.text(9);
  i.observer_json = st.text(10);
  i.software_version = st.text(11);
  i.gl_vendor = st.text(12);
  i.gl_renderer = st.text(13);
  i.screen_width = int(st.int64(14));
  i.screen_height = int(st.int64(15));
  i.refresh_hz = st.real(16);
  i.stimulus_set_name = st.text(17);
  i.stimulus_set_hash = st.text(18);
  i.walkers_json = st.text(19);
  i.participant_index = st.opt_int(20);
  i.counterbalancing = st.text(21);
  i.study_seed = st.opt_int64(22);
  i.plan_seed = st.opt_int64(23);
  i.position_rotation = st.opt_int(24);
  Stmt r(db_, "SELECT DISTINCT responder FROM attempt WHERE session_uuid = ?1 AND responder IS NOT NULL ORDER BY 1");
  if (!r.ok()) return sql_error(path_, "attempt", db_);
  r.bind(1, *u);
  int rc;
  while ((rc = r.step()) == SQLITE_ROW) i.responders.push_back(r.text(0));
  if (rc != SQLITE_DONE) return sql_error(path_, "attempt", db_);
  return i;
}

Result<std::vector<PlannedScreen>> SessionDb::plan(const std::string& uuid) const {
  if (engine_) return engine_->plan(uuid);
  auto u = resolve_uuid(uuid);
  if (!u) return u.error();
  Stmt st(db_,
          "SELECT slot, practice, top_left, top_right, bottom_left, bottom_right, phase_top_left,"
          " phase_top_right, phase_bottom_left, phase_bottom_right FROM plan WHERE session_uuid = ?1"
          " ORDER BY practice DESC, slot");
  if (!st.ok()) return sql_error(path_, "plan", db_);
  st.bind(1, *u);
  std::vector<PlannedScreen> out;
  int rc;
  while ((rc = st.step()) == SQLITE_ROW) {
    PlannedScreen p;
    p.slot = int(st.int64(0));
    p.practice = st.int64(1) != 0;
    for (int k = 0; k < 4; ++k) p.walkers[k] = st.text(2 + k);
    for (int k = 0; k < 4; ++k) p.phases[k] = st.real(6 + k);
    out.push_back(std::move(p));
  }
  if (rc != SQLITE_DONE) return sql_error(path_, "plan", db_);
  return out;
}

Result<std::vector<AttemptRecord>> SessionDb::attempts(const std::string& uuid) const {
  if (engine_) return engine_->attempts(uuid);
  auto u = resolve_uuid(uuid);
  if (!u) return u.error();
  Stmt st(db_,
          "SELECT practice, trial, attempt, slot, top_left, top_right, bottom_left, bottom_right,"
          " phase_top_left, phase_top_right, phase_bottom_left, phase_bottom_right, outcome, chosen_1,"
          " chosen_2, onset_s, first_click_s, second_click_s, input_method, frames_drawn, frames_dropped,"
          " longest_frame_s, ended_at, responder FROM attempt WHERE session_uuid = ?1"
          " ORDER BY practice DESC, trial, attempt");
  if (!st.ok()) return sql_error(path_, "attempt", db_);
  st.bind(1, *u);
  std::vector<AttemptRecord> out;
  int rc;
  while ((rc = st.step()) == SQLITE_ROW) {
    AttemptRecord a;
    a.practice = st.int64(0) != 0;
    a.trial = int(st.int64(1));
    a.attempt = int(st.int64(2));
    a.slot = int(st.int64(3));
    for (int k = 0; k < 4; ++k) a.walkers[k] = st.text(4 + k);
    for (int k = 0; k < 4; ++k) a.phases[k] = st.real(8 + k);
    a.outcome = parse_outcome(st.text(12));
    a.chosen_1 = st.text(13);
    a.chosen_2 = st.text(14);
    a.onset_s = st.opt_real(15);
    a.first_click_s = st.opt_real(16);
    a.second_click_s = st.opt_real(17);
    a.input_method = st.text(18);
    a.frames_drawn = int(st.int64(19));
    a.frames_dropped = int(st.int64(20));
    a.longest_frame_s = st.opt_real(21);
    a.ended_at = st.text(22);
    a.responder = st.text(23);
    out.push_back(std::move(a));
  }
  if (rc != SQLITE_DONE) return sql_error(path_, "attempt", db_);
  return out;
}

Result<std::vector<EventRecord>> SessionDb::events(const std::string& uuid) const {
  if (engine_) return engine_->events(uuid);
  auto u = resolve_uuid(uuid);
  if (!u) return u.error();
  Stmt st(db_, "SELECT t_s, at, kind, detail FROM event WHERE session_uuid = ?1 ORDER BY rowid");
  if (!st.ok()) return sql_error(path_, "event", db_);
  st.bind(1, *u);
  std::vector<EventRecord> out;
  int rc;
  while ((rc = st.step()) == SQLITE_ROW) out.push_back(EventRecord{st.real(0), st.text(1), st.text(2), st.text(3)});
  if (rc != SQLITE_DONE) return sql_error(path_, "event", db_);
  return out;
}

Result<std::string> SessionDb::stimulus_size(const std::string& uuid) const {
  if (engine_) return engine_->stimulus_size(uuid);
  auto u = resolve_uuid(uuid);
  if (!u) return u.error();
  Stmt st(db_, "SELECT stimulus_size FROM session WHERE uuid = ?1");
  if (!st.ok()) return sql_error(path_, "session stimulus_size", db_);
  st.bind(1, *u);
  if (st.step() != SQLITE_ROW) return sql_error(path_, "session stimulus_size", db_);
  return st.text(0);
}

Result<std::vector<CheckRecord>> SessionDb::checks(const std::string& uuid) const {
  if (engine_) return engine_->checks(uuid);
  auto u = resolve_uuid(uuid);
  if (!u) return u.error();
  Stmt st(db_,
          "SELECT at, name, measured, value, unit, threshold, result FROM session_check WHERE session_uuid = ?1"
          " ORDER BY rowid");
  if (!st.ok()) return sql_error(path_, "session_check", db_);
  st.bind(1, *u);
  std::vector<CheckRecord> out;
  int rc;
  while ((rc = st.step()) == SQLITE_ROW)
    out.push_back(CheckRecord{st.text(0), st.text(1), st.text(2), st.opt_real(3), st.text(4), st.text(5), st.text(6)});
  if (rc != SQLITE_DONE) return sql_error(path_, "session_check", db_);
  return out;
}

Status SessionDb::copy_into(SessionDb& target) const {
  if (target.schema_version() != schema_version())
    return InputError{target.path_, "", "schema version " + std::to_string(target.schema_version()) +
                                            " differs from " + path_ + " (" + std::to_string(schema_version()) + ")"};
  auto uuids = session_uuids();
  if (!uuids) return uuids.error();
  auto existing = target.session_uuids();
  if (!existing) return existing.error();
  for (const auto& u : *uuids) {
    // A session already in the target is the same session: merging it twice
    // must count it once, so it is skipped.
    bool present = false;
    for (const auto& e : *existing) present = present || e == u;
    if (present) continue;
    if (auto s = target.copy_session_from(*this, u); !s) return s.error();
  }
  return Ok{};
}

Result<bool> SessionDb::copy_session_from(const SessionStorage& source, const std::string& u) {
  if (engine_ || !db_) return InputError{path_, "merge " + u, "not a writable SQLite database"};
  {
    // One lookup, not a list of every session: merges of thousands of files stay linear.
    Stmt st(db_, "SELECT 1 FROM session WHERE uuid = ?1");
    if (!st.ok()) return sql_error(path_, "merge " + u, db_);
    st.bind(1, u);
    const int rc = st.step();
    if (rc == SQLITE_ROW) return false;
    if (rc != SQLITE_DONE) return sql_error(path_, "merge " + u, db_);
  }
  auto info = source.session(u);
  if (!info) return info.error();
  auto pl = source.plan(u);
  if (!pl) return pl.error();
  auto at = source.attempts(u);
  if (!at) return at.error();
  auto ev = source.events(u);
  if (!ev) return ev.error();
  auto size = source.stimulus_size(u);
  if (!size) return size.error();
  auto ck = source.checks(u);
  if (!ck) return ck.error();
  sqlite3* t = db_;
  const std::string& tp = path_;
  Status s = in_transaction(t, tp, "merge " + u, [&]() -> Status {
    if (auto r = insert_session(t, tp, *info); !r) return r;
    if (auto r = insert_plan(t, tp, u, *pl); !r) return r;
    for (const auto& a : *at)
      if (auto r = insert_attempt(t, tp, u, a); !r) return r;
    for (const auto& e : *ev)
      if (auto r = insert_event(t, tp, u, e); !r) return r;
    if (auto r = update_stimulus_size(t, tp, u, *size); !r) return r;
    for (const auto& c : *ck)
      if (auto r = insert_check(t, tp, u, c); !r) return r;
    return Ok{};
  });
  if (!s) return s.error();
  checkpoint(t);
  return true;
}

}  // namespace plm::schema
