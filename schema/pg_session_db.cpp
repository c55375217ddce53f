// Session records in PostgreSQL: migrations, the advisory one-writer lock,
// one statement (or transaction) per write, readers for analysis and export.
#include "schema/pg_session_db.h"

#include <iterator>

#include "schema/pg_migrations.inc.h"
#include "schema/session_db.h"

namespace plm::schema {
namespace {

using generated::kPgMigrations;

constexpr const char* kNoSchema =
    "no plm session tables in this database (plm-serve --db URL creates them; is it the right database?)";

PgParams& positive_or_null(PgParams& p, double v) { return v > 0 ? p.number(v) : p.null(); }

// The schema version recorded in the database; 0 when it has no plm tables.
Result<int> read_version(const PgConnection& c) {
  auto t = c.run("SELECT to_regclass('plm_schema_migration') IS NOT NULL", PgParams{}, "schema");
  if (!t) return t.error();
  if (t->text(0, 0) != "t") return 0;
  auto v = c.run("SELECT coalesce(max(version), 0) FROM plm_schema_migration", PgParams{}, "schema");
  if (!v) return v.error();
  return int(v->int64(0, 0));
}

Status known_version(const PgConnection& c, int v) {
  if (v > latest_pg_schema_version())
    return InputError{c.name(), "", "schema version " + std::to_string(v) + " is newer than this build (" +
                                        std::to_string(latest_pg_schema_version()) + ")"};
  return Ok{};
}

// Runs `body` between BEGIN and COMMIT; rolls back on failure.
template <class F>
Status in_transaction(const PgConnection& c, const std::string& where, F&& body) {
  if (auto s = c.run_script("BEGIN", where); !s) return s;
  Status s = body();
  if (s) s = c.run_script("COMMIT", where);
  if (!s) c.run_script("ROLLBACK", where);
  return s;
}

Status migrate(const PgConnection& c) {
  return in_transaction(c, "migration", [&]() -> Status {
    // Several servers may start at once on a new database: one migrates, the others wait and find it done.
    if (auto s = c.run("SELECT pg_advisory_xact_lock(hashtextextended('plm schema migration', 0))", PgParams{},
                       "migration");
        !s)
      return s.error();
    if (auto s = c.run_script("CREATE TABLE IF NOT EXISTS plm_schema_migration (version INTEGER PRIMARY KEY,"
                              " name TEXT NOT NULL, applied_at TIMESTAMPTZ NOT NULL DEFAULT now())",
                              "migration");
        !s)
      return s;
    auto v = read_version(c);
    if (!v) return v.error();
    if (auto s = known_version(c, *v); !s) return s;
    for (const auto& m : kPgMigrations) {
      if (m.version <= *v) continue;
      const std::string where = std::string("migration postgresql/") + m.name;
      if (auto s = c.run_script(m.sql, where); !s) return s;
      if (auto s = c.run("INSERT INTO plm_schema_migration (version, name) VALUES ($1, $2)",
                         PgParams{}.number(static_cast<long long>(m.version)).text(m.name), where);
          !s)
        return s.error();
    }
    return Ok{};
  });
}

Status insert_session(const PgConnection& c, const SessionInfo& i) {
  PgParams p;
  p.text(i.uuid).text(i.participant).text_or_null(i.demographics_json);
  p.text(i.started_at.empty() ? utc_now_iso8601() : i.started_at).text_or_null(i.ended_at);
  p.text(to_string(i.status)).number(i.seed).text(i.design).text(i.config_json).text(i.mode);
  p.text_or_null(i.observer_json).text(i.software_version).text_or_null(i.gl_vendor).text_or_null(i.gl_renderer);
  positive_or_null(p, i.screen_width);
  positive_or_null(p, i.screen_height);
  positive_or_null(p, i.refresh_hz);
  p.text(i.stimulus_set_name).text(i.stimulus_set_hash).text(i.walkers_json.empty() ? "[]" : i.walkers_json);
  p.number(i.participant_index).text_or_null(i.counterbalancing).number(i.study_seed).number(i.plan_seed);
  p.number(i.position_rotation);
  auto r = c.run(
      "INSERT INTO session (uuid, participant, demographics, started_at, ended_at, status, seed, design,"
      " config, mode, observer, software_version, gl_vendor, gl_renderer, screen_width, screen_height,"
      " refresh_hz, stimulus_set_name, stimulus_set_hash, walkers, participant_index, counterbalancing,"
      " study_seed, plan_seed, position_rotation)"
      " VALUES ($1,$2,$3,$4,$5,$6,$7,$8,$9,$10,$11,$12,$13,$14,$15,$16,$17,$18,$19,$20,$21,$22,$23,$24,$25)",
      p, "session " + i.uuid);
  if (!r) return r.error();
  return Ok{};
}

Status insert_plan(const PgConnection& c, const std::string& uuid, const std::vector<PlannedScreen>& plan) {
  for (const auto& s : plan) {
    PgParams p;
    p.text(uuid).number(static_cast<long long>(s.slot)).number(s.practice ? 1LL : 0LL);
    for (const auto& w : s.walkers) p.text(w);
    for (double f : s.phases) p.number(f);
    auto r = c.run(
        "INSERT INTO plan (session_uuid, slot, practice, top_left, top_right, bottom_left, bottom_right,"
        " phase_top_left, phase_top_right, phase_bottom_left, phase_bottom_right)"
        " VALUES ($1,$2,$3,$4,$5,$6,$7,$8,$9,$10,$11)",
        p, std::string("plan ") + (s.practice ? "practice " : "") + "slot " + std::to_string(s.slot));
    if (!r) return r.error();
  }
  return Ok{};
}

}  // namespace

int latest_pg_schema_version() { return kPgMigrations[std::size(kPgMigrations) - 1].version; }

Status PgSessionDb::prepare(const std::string& url) {
  auto c = PgConnection::open(url);
  if (!c) return c.error();
  return migrate(*c);
}

Result<PgSessionDb> PgSessionDb::open_read_only(const std::string& url) {
  auto c = PgConnection::open(url);
  if (!c) return c.error();
  auto v = read_version(*c);
  if (!v) return v.error();
  if (*v == 0) return InputError{c->name(), "", kNoSchema};
  if (auto s = known_version(*c, *v); !s) return s.error();
  // Reading only: a mistake in analysis code cannot change the study's records.
  if (auto s = c->run_script("SET default_transaction_read_only = on", "session"); !s) return s.error();
  return PgSessionDb(std::move(*c), *v);
}

Result<PgSessionDb> PgSessionDb::claim(const std::string& url, const std::string& participant, bool& held_elsewhere) {
  held_elsewhere = false;
  auto c = PgConnection::open(url);
  if (!c) return c.error();
  auto v = read_version(*c);
  if (!v) return v.error();
  if (*v != latest_pg_schema_version())
    return InputError{c->name(), "", *v == 0 ? kNoSchema : "schema version " + std::to_string(*v) + " is not this build's"};
  PgSessionDb db(std::move(*c), *v);
  db.participant_ = participant;
  auto got = db.lock_participant();
  if (!got) return got.error();
  if (!*got) {
    held_elsewhere = true;
    return InputError{db.name(), "session lock", "participant " + participant + " is being run by another process"};
  }
  return db;
}

Result<bool> PgSessionDb::lock_participant() const {
  // Session-level (not transaction-level): held until this connection closes.
  auto got = conn_.run("SELECT pg_try_advisory_lock(hashtextextended('plm session ' || $1, 0))",
                       PgParams{}.text(participant_), "session lock");
  if (!got) return got.error();
  return got->text(0, 0) == "t";
}

Result<std::string> PgSessionDb::find_session() const {
  auto r = conn_.run("SELECT uuid FROM session WHERE participant = $1", PgParams{}.text(participant_), "session");
  if (!r) return r.error();
  return r->size() ? r->text(0, 0) : std::string();
}

Status PgSessionDb::create(const SessionInfo& info, const std::vector<PlannedScreen>& plan) {
  if (participant_.empty() || info.participant != participant_)
    return InputError{name(), "session", "participant " + info.participant + " is not the one claimed"};
  if (info.uuid.empty()) return InputError{name(), "session", "uuid is empty"};
  Status s = in_transaction(conn_, "session", [&]() -> Status {
    if (auto a = insert_session(conn_, info); !a) return a;
    return insert_plan(conn_, info.uuid, plan);
  });
  if (s) session_uuid_ = info.uuid;
  return s;
}

// ---- writers ----

Status PgSessionDb::writable(const std::string& where) const {
  if (session_uuid_.empty()) return InputError{name(), where, "database not opened for a session"};
  return Ok{};
}

Status PgSessionDb::write(const char* sql, const PgParams& params, const std::string& where) {
  if (auto s = writable(where); !s) return s;
  auto r = conn_.run(sql, params, where);
  if (r) return Ok{};
  // The server went away (a restart) since the last write: the lock went with
  // the old connection, so it must be ours again before anything is written.
  if (conn_.alive() || participant_.empty() || !conn_.reconnect()) return r.error();
  auto locked = lock_participant();
  if (!locked) return locked.error();
  if (!*locked)
    return InputError{name(), where, "the connection was lost and participant " + participant_ +
                                         " is now run by another process; nothing written"};
  auto again = conn_.run(sql, params, where);
  if (!again) return again.error();
  return Ok{};
}

Status PgSessionDb::append_attempt(const AttemptRecord& a) {
  PgParams p;
  p.text(session_uuid_).number(a.practice ? 1LL : 0LL).number(static_cast<long long>(a.trial));
  p.number(static_cast<long long>(a.attempt)).number(static_cast<long long>(a.slot));
  for (const auto& w : a.walkers) p.text(w);
  for (double f : a.phases) p.number(f);
  p.text(to_string(a.outcome)).text_or_null(a.chosen_1).text_or_null(a.chosen_2);
  p.number(a.onset_s).number(a.first_click_s).number(a.second_click_s).text_or_null(a.input_method);
  p.number(static_cast<long long>(a.frames_drawn)).number(static_cast<long long>(a.frames_dropped));
  p.number(a.longest_frame_s).text(a.ended_at.empty() ? utc_now_iso8601() : a.ended_at).text_or_null(a.responder);
  return write(
      "INSERT INTO attempt (session_uuid, practice, trial, attempt, slot, top_left, top_right, bottom_left,"
      " bottom_right, phase_top_left, phase_top_right, phase_bottom_left, phase_bottom_right, outcome,"
      " chosen_1, chosen_2, onset_s, first_click_s, second_click_s, input_method, frames_drawn,"
      " frames_dropped, longest_frame_s, ended_at, responder)"
      " VALUES ($1,$2,$3,$4,$5,$6,$7,$8,$9,$10,$11,$12,$13,$14,$15,$16,$17,$18,$19,$20,$21,$22,$23,$24,$25)",
      p,
      std::string("attempt ") + (a.practice ? "practice " : "") + "trial " + std::to_string(a.trial) + " attempt " +
          std::to_string(a.attempt));
}

Status PgSessionDb::append_event(const EventRecord& e) {
  return write("INSERT INTO event (session_uuid, t_s, at, kind, detail) VALUES ($1,$2,$3,$4,$5)",
               PgParams{}.text(session_uuid_).number(e.t_s).text(e.at.empty() ? utc_now_iso8601() : e.at)
                   .text(e.kind).text_or_null(e.detail),
               "event " + e.kind);
}

Status PgSessionDb::set_status(SessionStatus status, const std::string& ended_at) {
  return write("UPDATE session SET status = $1, ended_at = $2 WHERE uuid = $3",
               PgParams{}.text(to_string(status)).text_or_null(ended_at).text(session_uuid_), "session");
}

Status PgSessionDb::set_display(const std::string& gl_vendor, const std::string& gl_renderer, int screen_width,
                                int screen_height, double refresh_hz) {
  PgParams p;
  p.text_or_null(gl_vendor).text_or_null(gl_renderer);
  positive_or_null(p, screen_width);
  positive_or_null(p, screen_height);
  positive_or_null(p, refresh_hz);
  p.text(session_uuid_);
  return write("UPDATE session SET gl_vendor = $1, gl_renderer = $2, screen_width = $3,"
               " screen_height = $4, refresh_hz = $5 WHERE uuid = $6",
               p, "session");
}

Status PgSessionDb::set_demographics(const std::string& demographics_json) {
  return write("UPDATE session SET demographics = $1 WHERE uuid = $2",
               PgParams{}.text_or_null(demographics_json).text(session_uuid_), "session demographics");
}

Status PgSessionDb::set_stimulus_size(const std::string& stimulus_size_json) {
  return write("UPDATE session SET stimulus_size = $1 WHERE uuid = $2",
               PgParams{}.text_or_null(stimulus_size_json).text(session_uuid_), "session stimulus_size");
}

Status PgSessionDb::append_checks(const std::vector<CheckRecord>& rows) {
  if (auto s = writable("session_check"); !s) return s;
  return in_transaction(conn_, "session_check", [&]() -> Status {
    for (const auto& c : rows) {
      auto r = conn_.run(
          "INSERT INTO session_check (session_uuid, at, name, measured, value, unit, threshold, result)"
          " VALUES ($1,$2,$3,$4,$5,$6,$7,$8)",
          PgParams{}.text(session_uuid_).text(c.at.empty() ? utc_now_iso8601() : c.at).text(c.name)
              .text(c.measured).number(c.value).text_or_null(c.unit).text_or_null(c.threshold).text(c.result),
          "session_check " + c.name);
      if (!r) return r.error();
    }
    return Ok{};
  });
}

// ---- readers ----

Result<std::vector<std::string>> PgSessionDb::session_uuids() const {
  // Byte order (COLLATE "C"), as SQLite sorts, whatever the database's locale.
  auto r = conn_.run("SELECT uuid FROM session ORDER BY started_at COLLATE \"C\", uuid COLLATE \"C\"", PgParams{},
                     "session");
  if (!r) return r.error();
  std::vector<std::string> out;
  for (int i = 0; i < r->size(); ++i) out.push_back(r->text(i, 0));
  return out;
}

Result<std::string> PgSessionDb::resolve_uuid(const std::string& uuid) const {
  if (!uuid.empty()) return uuid;
  if (!session_uuid_.empty()) return session_uuid_;
  auto all = session_uuids();
  if (!all) return all.error();
  if (all->size() != 1)
    return InputError{name(), "session", "the database holds " + std::to_string(all->size()) + " sessions; name one by uuid"};
  return all->front();
}

Result<SessionInfo> PgSessionDb::session(const std::string& uuid) const {
  auto u = resolve_uuid(uuid);
  if (!u) return u.error();
  auto r = conn_.run(
      "SELECT uuid, participant, demographics, started_at, ended_at, status, seed, design, config, mode,"
      " observer, software_version, gl_vendor, gl_renderer, screen_width, screen_height, refresh_hz,"
      " stimulus_set_name, stimulus_set_hash, walkers, participant_index, counterbalancing, study_seed,"
      " plan_seed, position_rotation FROM session WHERE uuid = $1",
      PgParams{}.text(*u), "session");
  if (!r) return r.error();
  if (r->size() != 1) return InputError{name(), "session", "no session with uuid " + *u};
  SessionInfo i;
  i.uuid = r->text(0, 0);
  i.participant = r->text(0, 1);
  i.demographics_json = r->text(0, 2);
  i.started_at = r->text(0, 3);
  i.ended_at = r->text(0, 4);
  i.status = parse_status(r->text(0, 5));
  i.seed = r->int64(0, 6);
  i.design = r->text(0, 7);
  i.config_json = r->text(0, 8);
  i.mode = r->text(0, 9);
  i.observer_json = r->text(0, 10);
  i.software_version = r->text(0, 11);
  i.gl_vendor = r->text(0, 12);
  i.gl_renderer = r->text(0, 13);
  i.screen_width = int(r->int64(0, 14));
  i.screen_height = int(r->int64(0, 15));
  i.refresh_hz = r->real(0, 16);
  i.stimulus_set_name = r->text(0, 17);
  i.stimulus_set_hash = r->text(0, 18);
  i.walkers_json = r->text(0, 19);
  i.participant_index = r->opt_int(0, 20);
  i.counterbalancing = r->text(0, 21);
  i.study_seed = r->opt_int64(0, 22);
  i.plan_seed = r->opt_int64(0, 23);
  i.position_rotation = r->opt_int(0, 24);
  auto resp = conn_.run(
      "SELECT DISTINCT responder COLLATE \"C\" FROM attempt WHERE session_uuid = $1 AND responder IS NOT NULL"
      " ORDER BY 1",
      PgParams{}.text(*u), "attempt");
  if (!resp) return resp.error();
  for (int k = 0; k < resp->size(); ++k) i.responders.push_back(resp->text(k, 0));
  return i;
}

Result<std::vector<PlannedScreen>> PgSessionDb::plan(const std::string& uuid) const {
  auto u = resolve_uuid(uuid);
  if (!u) return u.error();
  auto r = conn_.run(
      "SELECT slot, practice, top_left, top_right, bottom_left, bottom_right, phase_top_left,"
      " phase_top_right, phase_bottom_left, phase_bottom_right FROM plan WHERE session_uuid = $1"
      " ORDER BY practice DESC, slot",
      PgParams{}.text(*u), "plan");
  if (!r) return r.error();
  std::vector<PlannedScreen> out(size_t(r->size()));
  for (int i = 0; i < r->size(); ++i) {
    PlannedScreen& p = out[size_t(i)];
    p.slot = int(r->int64(i, 0));
    p.practice = r->int64(i, 1) != 0;
    for (int k = 0; k < 4; ++k) p.walkers[size_t(k)] = r->text(i, 2 + k);
    for (int k = 0; k < 4; ++k) p.phases[size_t(k)] = r->real(i, 6 + k);
  }
  return out;
}

Result<std::vector<AttemptRecord>> PgSessionDb::attempts(const std::string& uuid) const {
  auto u = resolve_uuid(uuid);
  if (!u) return u.error();
  auto r = conn_.run(
      "SELECT practice, trial, attempt, slot, top_left, top_right, bottom_left, bottom_right,"
      " phase_top_left, phase_top_right, phase_bottom_left, phase_bottom_right, outcome, chosen_1,"
      " chosen_2, onset_s, first_click_s, second_click_s, input_method, frames_drawn, frames_dropped,"
      " longest_frame_s, ended_at, responder FROM attempt WHERE session_uuid = $1"
      " ORDER BY practice DESC, trial, attempt",
      PgParams{}.text(*u), "attempt");
  if (!r) return r.error();
  std::vector<AttemptRecord> out(size_t(r->size()));
  for (int i = 0; i < r->size(); ++i) {
    AttemptRecord& a = out[size_t(i)];
    a.practice = r->int64(i, 0) != 0;
    a.trial = int(r->int64(i, 1));
    a.attempt = int(r->int64(i, 2));
    a.slot = int(r->int64(i, 3));
    for (int k = 0; k < 4; ++k) a.walkers[size_t(k)] = r->text(i, 4 + k);
    for (int k = 0; k < 4; ++k) a.phases[size_t(k)] = r->real(i, 8 + k);
    a.outcome = parse_outcome(r->text(i, 12));
    a.chosen_1 = r->text(i, 13);
    a.chosen_2 = r->text(i, 14);
    a.onset_s = r->opt_real(i, 15);
    a.first_click_s = r->opt_real(i, 16);
    a.second_click_s = r->opt_real(i, 17);
    a.input_method = r->text(i, 18);
    a.frames_drawn = int(r->int64(i, 19));
    a.frames_dropped = int(r->int64(i, 20));
    a.longest_frame_s = r->opt_real(i, 21);
    a.ended_at = r->text(i, 22);
    a.responder = r->text(i, 23);
  }
  return out;
}

Result<std::vector<EventRecord>> PgSessionDb::events(const std::string& uuid) const {
  auto u = resolve_uuid(uuid);
  if (!u) return u.error();
  auto r = conn_.run("SELECT t_s, at, kind, detail FROM event WHERE session_uuid = $1 ORDER BY id",
                     PgParams{}.text(*u), "event");
  if (!r) return r.error();
  std::vector<EventRecord> out;
  for (int i = 0; i < r->size(); ++i) out.push_back({r->real(i, 0), r->text(i, 1), r->text(i, 2), r->text(i, 3)});
  return out;
}

Result<std::string> PgSessionDb::stimulus_size(const std::string& uuid) const {
  auto u = resolve_uuid(uuid);
  if (!u) return u.error();
  auto r = conn_.run("SELECT stimulus_size FROM session WHERE uuid = $1", PgParams{}.text(*u), "session stimulus_size");
  if (!r) return r.error();
  if (r->size() != 1) return InputError{name(), "session", "no session with uuid " + *u};
  return r->text(0, 0);
}

Result<std::vector<CheckRecord>> PgSessionDb::checks(const std::string& uuid) const {
  auto u = resolve_uuid(uuid);
  if (!u) return u.error();
  auto r = conn_.run(
      "SELECT at, name, measured, value, unit, threshold, result FROM session_check WHERE session_uuid = $1"
      " ORDER BY id",
      PgParams{}.text(*u), "session_check");
  if (!r) return r.error();
  std::vector<CheckRecord> out;
  for (int i = 0; i < r->size(); ++i)
    out.push_back({r->text(i, 0), r->text(i, 1), r->text(i, 2), r->opt_real(i, 3), r->text(i, 4), r->text(i, 5),
                   r->text(i, 6)});
  return out;
}

}  // namespace plm::schema
