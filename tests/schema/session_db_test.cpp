// The session database against real SQLite files in a temporary folder.
#include "schema/session_db.h"

#include <gtest/gtest.h>
#include <sqlite3.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

namespace fs = std::filesystem;
using namespace plm::schema;

namespace {

struct TempDir {
  fs::path dir;
  TempDir() {
    dir = fs::temp_directory_path() / ("plm-schema-test-" + new_uuid());
    fs::create_directories(dir);
  }
  ~TempDir() { fs::remove_all(dir); }
  std::string file(const std::string& name) const { return (dir / name).string(); }
};

SessionInfo make_info(const std::string& participant) {
  SessionInfo i;
  i.uuid = new_uuid();
  i.participant = participant;
  i.started_at = utc_now_iso8601();
  i.seed = 42;
  i.design = "balanced";
  i.config_json = R"({"trials":63})";
  i.mode = "headless";
  i.observer_json = R"({"noise_sd":0.05})";
  i.software_version = "test";
  i.stimulus_set_name = "default21";
  i.stimulus_set_hash = "abc123";
  i.walkers_json = R"([{"id":"M1"},{"id":"M2"},{"id":"F1"},{"id":"F2"}])";
  return i;
}

std::vector<PlannedScreen> make_plan(int n) {
  std::vector<PlannedScreen> plan;
  PlannedScreen pr;
  pr.slot = 0;
  pr.practice = true;
  pr.walkers = {"F2", "F1", "M2", "M1"};
  pr.phases = {0.9, 0.8, 0.7, 0.6};
  plan.push_back(pr);
  for (int s = 0; s < n; ++s) {
    PlannedScreen p;
    p.slot = s;
    p.walkers = {"M1", "M2", "F1", "F2"};
    p.phases = {0.1 * s, 0.25, 0.5, 0.75};
    plan.push_back(p);
  }
  return plan;
}

AttemptRecord make_attempt(int trial, int attempt, Outcome o) {
  AttemptRecord a;
  a.trial = trial;
  a.attempt = attempt;
  a.slot = trial - 1 + attempt - 1;
  a.walkers = {"M1", "M2", "F1", "F2"};
  a.phases = {0.1, 0.2, 0.3, 0.4};
  a.outcome = o;
  a.onset_s = 1.5 + trial;
  if (o == Outcome::answered) {
    a.chosen_1 = "M2";
    a.chosen_2 = "F1";
    a.first_click_s = 0.8;
    a.second_click_s = 1.9;
    a.input_method = "mouse";
  }
  a.frames_drawn = 600;
  a.frames_dropped = 2;
  a.longest_frame_s = 0.034;
  a.ended_at = utc_now_iso8601();
  return a;
}

}  // namespace

TEST(SessionDb, RoundTripSessionPlanAttemptsEvents) {
  TempDir t;
  SessionInfo info = make_info("P01");
  auto plan = make_plan(5);
  {
    auto db = SessionDb::create(t.file("s.sqlite"), info, plan);
    ASSERT_TRUE(db.ok()) << db.error().to_string();
    EXPECT_EQ(db->schema_version(), latest_schema_version());
    ASSERT_TRUE(db->append_attempt(make_attempt(1, 1, Outcome::timeout)).ok());
    ASSERT_TRUE(db->append_attempt(make_attempt(1, 2, Outcome::answered)).ok());
    ASSERT_TRUE(db->append_event({3.25, utc_now_iso8601(), "focus_lost", "window"}).ok());
    ASSERT_TRUE(db->set_display("Mesa", "llvmpipe", 1920, 1080, 59.9).ok());
    ASSERT_TRUE(db->set_status(SessionStatus::completed, "2026-12-13T10:00:00.000Z").ok());
  }
  auto db = SessionDb::open_read_only(t.file("s.sqlite"));
  ASSERT_TRUE(db.ok()) << db.error().to_string();
  auto s = db->session();
  ASSERT_TRUE(s.ok()) << s.error().to_string();
  EXPECT_EQ(s->uuid, info.uuid);
  EXPECT_EQ(s->participant, "P01");
  EXPECT_EQ(s->status, SessionStatus::completed);
  EXPECT_EQ(s->ended_at, "2026-12-13T10:00:00.000Z");
  EXPECT_EQ(s->seed, 42);
  EXPECT_EQ(s->design, "balanced");
  EXPECT_EQ(s->config_json, info.config_json);
  EXPECT_EQ(s->observer_json, info.observer_json);
  EXPECT_EQ(s->demographics_json, "");
  EXPECT_EQ(s->gl_renderer, "llvmpipe");
  EXPECT_EQ(s->screen_width, 1920);
  EXPECT_DOUBLE_EQ(s->refresh_hz, 59.9);
  EXPECT_EQ(s->stimulus_set_hash, "abc123");
  EXPECT_EQ(s->walkers_json, info.walkers_json);

  auto p = db->plan();
  ASSERT_TRUE(p.ok());
  ASSERT_EQ(p->size(), plan.size());
  for (size_t i = 0; i < plan.size(); ++i) {
    EXPECT_EQ((*p)[i].slot, plan[i].slot);
    EXPECT_EQ((*p)[i].practice, plan[i].practice);
    EXPECT_EQ((*p)[i].walkers, plan[i].walkers);
    EXPECT_EQ((*p)[i].phases, plan[i].phases);
  }

  auto a = db->attempts();
  ASSERT_TRUE(a.ok());
  ASSERT_EQ(a->size(), 2u);
  EXPECT_EQ((*a)[0].outcome, Outcome::timeout);
  EXPECT_EQ((*a)[0].chosen_1, "");
  EXPECT_FALSE((*a)[0].first_click_s.has_value());
  EXPECT_EQ((*a)[1].outcome, Outcome::answered);
  EXPECT_EQ((*a)[1].attempt, 2);
  EXPECT_EQ((*a)[1].chosen_1, "M2");
  EXPECT_EQ((*a)[1].chosen_2, "F1");
  EXPECT_DOUBLE_EQ(*(*a)[1].second_click_s, 1.9);
  EXPECT_DOUBLE_EQ(*(*a)[1].onset_s, 2.5);
  EXPECT_EQ((*a)[1].input_method, "mouse");
  EXPECT_EQ((*a)[1].frames_dropped, 2);
  EXPECT_DOUBLE_EQ(*(*a)[1].longest_frame_s, 0.034);

  auto e = db->events();
  ASSERT_TRUE(e.ok());
  ASSERT_EQ(e->size(), 1u);
  EXPECT_EQ((*e)[0].kind, "focus_lost");
  EXPECT_EQ((*e)[0].detail, "window");
  EXPECT_DOUBLE_EQ((*e)[0].t_s, 3.25);
}

TEST(SessionDb, PragmasAreWalAndForeignKeys) {
  TempDir t;
  auto db = SessionDb::create(t.file("s.sqlite"), make_info("P"), make_plan(1));
  ASSERT_TRUE(db.ok());
  sqlite3_stmt* st = nullptr;
  sqlite3_prepare_v2(db->handle(), "PRAGMA journal_mode", -1, &st, nullptr);
  ASSERT_EQ(sqlite3_step(st), SQLITE_ROW);
  EXPECT_STREQ(reinterpret_cast<const char*>(sqlite3_column_text(st, 0)), "wal");
  sqlite3_finalize(st);
  sqlite3_prepare_v2(db->handle(), "PRAGMA foreign_keys", -1, &st, nullptr);
  ASSERT_EQ(sqlite3_step(st), SQLITE_ROW);
  EXPECT_EQ(sqlite3_column_int(st, 0), 1);
  sqlite3_finalize(st);
  sqlite3_prepare_v2(db->handle(), "PRAGMA synchronous", -1, &st, nullptr);
  ASSERT_EQ(sqlite3_step(st), SQLITE_ROW);
  EXPECT_EQ(sqlite3_column_int(st, 0), 2);  // FULL
  sqlite3_finalize(st);
}

TEST(SessionDb, EachAttemptIsVisibleToAnotherConnectionAtOnce) {
  TempDir t;
  auto db = SessionDb::create(t.file("s.sqlite"), make_info("P"), make_plan(3));
  ASSERT_TRUE(db.ok());
  auto reader = SessionDb::open_read_only(t.file("s.sqlite"));
  ASSERT_TRUE(reader.ok()) << reader.error().to_string();
  for (int k = 1; k <= 3; ++k) {
    ASSERT_TRUE(db->append_attempt(make_attempt(k, 1, Outcome::answered)).ok());
    auto a = reader->attempts();
    ASSERT_TRUE(a.ok());
    EXPECT_EQ(a->size(), size_t(k));
  }
}

TEST(SessionDb, KeptStatementsFollowTheDatabaseWhenItIsMovedAndCloseWithIt) {
  // The per-trial writes keep their prepared statements on the connection:
  // they must move with it (construction and assignment) and go before it
  // closes, leaving a file another connection reads whole.
  TempDir t;
  auto made = SessionDb::create(t.file("s.sqlite"), make_info("P"), make_plan(4));
  ASSERT_TRUE(made.ok());
  SessionDb first = std::move(*made);
  ASSERT_TRUE(first.append_attempt(make_attempt(1, 1, Outcome::answered)).ok());
  ASSERT_TRUE(first.append_event({1.0, utc_now_iso8601(), "focus_lost", "window"}).ok());
  SessionDb second(std::move(first));
  ASSERT_TRUE(second.append_attempt(make_attempt(2, 1, Outcome::answered)).ok());
  {
    auto other = SessionDb::create(t.file("other.sqlite"), make_info("Q"), make_plan(2));
    ASSERT_TRUE(other.ok());
    ASSERT_TRUE(other->append_attempt(make_attempt(1, 1, Outcome::timeout)).ok());
    *other = std::move(second);  // closes other.sqlite with its kept statements
    ASSERT_TRUE(other->append_attempt(make_attempt(3, 1, Outcome::answered)).ok());
    ASSERT_TRUE(other->append_event({2.0, utc_now_iso8601(), "focus_gained", "window"}).ok());
  }
  auto a = SessionDb::open_read_only(t.file("s.sqlite"));
  ASSERT_TRUE(a.ok()) << a.error().to_string();
  EXPECT_EQ(a->attempts()->size(), 3u);
  EXPECT_EQ(a->events()->size(), 2u);
  auto b = SessionDb::open_read_only(t.file("other.sqlite"));
  ASSERT_TRUE(b.ok()) << b.error().to_string();
  EXPECT_EQ(b->attempts()->size(), 1u);
}

TEST(SessionDb, AnsweredAttemptWithoutChoiceIsRefusedAndNothingWritten) {
  TempDir t;
  auto db = SessionDb::create(t.file("s.sqlite"), make_info("P"), make_plan(3));
  ASSERT_TRUE(db.ok());
  AttemptRecord bad = make_attempt(1, 1, Outcome::answered);
  bad.chosen_2 = "";
  auto s = db->append_attempt(bad);
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(db->attempts()->size(), 0u);
  // A duplicate (trial, attempt) is refused too.
  ASSERT_TRUE(db->append_attempt(make_attempt(1, 1, Outcome::answered)).ok());
  EXPECT_FALSE(db->append_attempt(make_attempt(1, 1, Outcome::answered)).ok());
}

TEST(SessionDb, CreateRefusesExistingFile) {
  TempDir t;
  { std::ofstream(t.file("x.sqlite")) << "keep me"; }
  auto db = SessionDb::create(t.file("x.sqlite"), make_info("P"), make_plan(1));
  ASSERT_FALSE(db.ok());
  EXPECT_NE(db.error().message.find("already exists"), std::string::npos);
  std::ifstream in(t.file("x.sqlite"));
  std::string content;
  std::getline(in, content);
  EXPECT_EQ(content, "keep me");
}

TEST(SessionDb, TextFileIsNotADatabase) {
  TempDir t;
  { std::ofstream(t.file("notes.sqlite")) << "participant P01 was tired\nsecond line of notes that is long\n"; }
  auto db = SessionDb::open_read_only(t.file("notes.sqlite"));
  ASSERT_FALSE(db.ok());
  EXPECT_EQ(db.error().file, t.file("notes.sqlite"));
  EXPECT_NE(db.error().message.find("not an SQLite database"), std::string::npos) << db.error().to_string();
  auto w = SessionDb::open_for_append(t.file("notes.sqlite"));
  ASSERT_FALSE(w.ok());
  EXPECT_NE(w.error().message.find("not an SQLite database"), std::string::npos) << w.error().to_string();
}

TEST(SessionDb, EmptyFileIsNotASessionDatabase) {
  TempDir t;
  { std::ofstream(t.file("empty.sqlite")); }
  auto db = SessionDb::open_read_only(t.file("empty.sqlite"));
  ASSERT_FALSE(db.ok());
  EXPECT_NE(db.error().message.find("not a plm session database"), std::string::npos) << db.error().to_string();
}

TEST(SessionDb, MissingFileIsReported) {
  TempDir t;
  auto db = SessionDb::open_read_only(t.file("nope.sqlite"));
  ASSERT_FALSE(db.ok());
  EXPECT_NE(db.error().message.find("no such"), std::string::npos);
  EXPECT_FALSE(fs::exists(t.file("nope.sqlite")));
}

TEST(SessionDb, TruncatedFileIsCorrupt) {
  TempDir t;
  {
    auto db = SessionDb::create(t.file("s.sqlite"), make_info("P"), make_plan(400));
    ASSERT_TRUE(db.ok());
    for (int k = 1; k <= 200; ++k) ASSERT_TRUE(db->append_attempt(make_attempt(k, 1, Outcome::answered)).ok());
  }  // closing checkpoints the WAL into the main file
  ASSERT_FALSE(fs::exists(t.file("s.sqlite-wal")));
  auto size = fs::file_size(t.file("s.sqlite"));
  ASSERT_GT(size, 8 * 4096u);
  fs::resize_file(t.file("s.sqlite"), size / 2);
  auto db = SessionDb::open_read_only(t.file("s.sqlite"));
  ASSERT_FALSE(db.ok());
  EXPECT_NE(db.error().message.find("corrupt"), std::string::npos) << db.error().to_string();
}

TEST(SessionDb, NewerSchemaVersionIsRefused) {
  TempDir t;
  {
    auto db = SessionDb::create(t.file("s.sqlite"), make_info("P"), make_plan(1));
    ASSERT_TRUE(db.ok());
    ASSERT_EQ(sqlite3_exec(db->handle(), "PRAGMA user_version=7", nullptr, nullptr, nullptr), SQLITE_OK);
  }
  auto db = SessionDb::open_read_only(t.file("s.sqlite"));
  ASSERT_FALSE(db.ok());
  EXPECT_EQ(db.error().message,
            "schema version 7 is newer than this build (" + std::to_string(latest_schema_version()) + ")");
  EXPECT_FALSE(SessionDb::open_for_append(t.file("s.sqlite")).ok());
}

TEST(SessionDb, MergedFileHoldsSeveralSessions) {
  TempDir t;
  std::vector<std::string> uuids;
  for (int k = 0; k < 3; ++k) {
    SessionInfo info = make_info("P0" + std::to_string(k));
    uuids.push_back(info.uuid);
    auto db = SessionDb::create(t.file("s" + std::to_string(k) + ".sqlite"), info, make_plan(2));
    ASSERT_TRUE(db.ok());
    for (int a = 1; a <= k + 1; ++a) ASSERT_TRUE(db->append_attempt(make_attempt(a, 1, Outcome::answered)).ok());
    ASSERT_TRUE(db->append_event({1.0, "", "pause", ""}).ok());
  }
  auto merged = SessionDb::create_empty(t.file("merged.sqlite"));
  ASSERT_TRUE(merged.ok()) << merged.error().to_string();
  for (int k = 0; k < 3; ++k) {
    auto src = SessionDb::open_read_only(t.file("s" + std::to_string(k) + ".sqlite"));
    ASSERT_TRUE(src.ok());
    ASSERT_TRUE(src->copy_into(*merged).ok());
  }
  // Merging a session twice keeps it once.
  auto again = SessionDb::open_read_only(t.file("s1.sqlite"));
  ASSERT_TRUE(again->copy_into(*merged).ok());

  auto all = merged->session_uuids();
  ASSERT_TRUE(all.ok());
  EXPECT_EQ(all->size(), 3u);
  auto only = merged->session();
  ASSERT_FALSE(only.ok());
  EXPECT_NE(only.error().message.find("3 sessions"), std::string::npos);
  for (int k = 0; k < 3; ++k) {
    auto s = merged->session(uuids[k]);
    ASSERT_TRUE(s.ok());
    EXPECT_EQ(s->participant, "P0" + std::to_string(k));
    EXPECT_EQ(merged->attempts(uuids[k])->size(), size_t(k + 1));
    EXPECT_EQ(merged->plan(uuids[k])->size(), 3u);
    EXPECT_EQ(merged->events(uuids[k])->size(), 1u);
  }
  EXPECT_FALSE(merged->session("no-such-uuid").ok());
}

TEST(SessionDb, Uuid4Format) {
  std::string u = new_uuid();
  ASSERT_EQ(u.size(), 36u);
  EXPECT_EQ(u[14], '4');
  EXPECT_NE(u, new_uuid());
}

// ---- reading from read-only storage (issue 11, item 22) ----

namespace {

std::set<std::string> names_in(const fs::path& dir) {
  std::set<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) out.insert(e.path().filename().string());
  return out;
}

// A cleanly closed session with `n` answered trials.
void write_closed_session(const std::string& path, int n) {
  auto db = SessionDb::create(path, make_info("P"), make_plan(n));
  ASSERT_TRUE(db.ok()) << db.error().to_string();
  for (int k = 1; k <= n; ++k) ASSERT_TRUE(db->append_attempt(make_attempt(k, 1, Outcome::answered)).ok());
}

// Restores write permission so that TempDir can clean up.
struct Chmod {
  fs::path p;
  Chmod(const fs::path& path, fs::perms perms) : p(path) { fs::permissions(p, perms); }
  ~Chmod() { fs::permissions(p, fs::perms::owner_all, fs::perm_options::add); }
};

}  // namespace

TEST(SessionDbReadOnly, ReadingWritesNothingBesideTheFile) {
  TempDir t;
  write_closed_session(t.file("s.sqlite"), 3);
  ASSERT_EQ(names_in(t.dir), std::set<std::string>{"s.sqlite"});
  {
    auto db = SessionDb::open_read_only(t.file("s.sqlite"));
    ASSERT_TRUE(db.ok()) << db.error().to_string();
    EXPECT_EQ(db->attempts()->size(), 3u);
    EXPECT_EQ(names_in(t.dir), std::set<std::string>{"s.sqlite"});  // no -shm, no -wal while open
  }
  EXPECT_EQ(names_in(t.dir), std::set<std::string>{"s.sqlite"});
}

TEST(SessionDbReadOnly, Mode444FileInMode555Folder) {
  TempDir t;
  const fs::path ro = t.dir / "share";
  fs::create_directories(ro);
  const std::string f = (ro / "s.sqlite").string();
  write_closed_session(f, 4);
  Chmod file(f, fs::perms::owner_read | fs::perms::group_read | fs::perms::others_read);
  Chmod dir(ro, fs::perms::owner_read | fs::perms::owner_exec | fs::perms::group_read | fs::perms::group_exec |
                    fs::perms::others_read | fs::perms::others_exec);
  for (auto access : {SessionDb::ReadAccess::automatic, SessionDb::ReadAccess::immutable,
                      SessionDb::ReadAccess::snapshot}) {
    auto db = SessionDb::open_read_only(f, access);
    ASSERT_TRUE(db.ok()) << db.error().to_string();
    EXPECT_EQ(db->attempts()->size(), 4u);
    EXPECT_EQ(db->session()->participant, "P");
  }
  // Root ignores the permission bits, so this is what shows the fix there.
  EXPECT_EQ(names_in(ro), std::set<std::string>{"s.sqlite"});
}

TEST(SessionDbReadOnly, PathWithUriCharacters) {
  TempDir t;
  const std::string f = t.file("a b?c#d%20e&f=g.sqlite");
  write_closed_session(f, 2);
  auto db = SessionDb::open_read_only(f);
  ASSERT_TRUE(db.ok()) << db.error().to_string();
  EXPECT_EQ(db->attempts()->size(), 2u);
  EXPECT_FALSE(SessionDb::open_read_only(t.file("a b")).ok());
}

// A session copied while its writer was connected (or after a kill -9): the
// last attempts are only in the -wal. Reading must see them, and not by
// ignoring the -wal (what immutable alone would do).
TEST(SessionDbReadOnly, WalBesideTheFileIsRead) {
  TempDir t;
  auto writer = SessionDb::create(t.file("s.sqlite"), make_info("P"), make_plan(3));
  ASSERT_TRUE(writer.ok());
  // A reader holding a snapshot keeps the checkpoints from copying the new
  // attempts into the file: they stay in the -wal only (as in files of older builds).
  sqlite3* reader = nullptr;
  ASSERT_EQ(sqlite3_open(t.file("s.sqlite").c_str(), &reader), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(reader, "BEGIN; SELECT count(*) FROM attempt;", nullptr, nullptr, nullptr), SQLITE_OK);
  for (int k = 1; k <= 3; ++k) ASSERT_TRUE(writer->append_attempt(make_attempt(k, 1, Outcome::answered)).ok());
  sqlite3_exec(reader, "COMMIT", nullptr, nullptr, nullptr);
  sqlite3_close(reader);
  const fs::path ro = t.dir / "share";
  fs::create_directories(ro);
  const std::string f = (ro / "s.sqlite").string();
  fs::copy_file(t.file("s.sqlite"), f);
  fs::copy_file(t.file("s.sqlite-wal"), f + "-wal");
  ASSERT_GT(fs::file_size(f + "-wal"), 0u);
  Chmod dir(ro, fs::perms::owner_read | fs::perms::owner_exec);
  {
    // The negative control: the file alone (immutable) misses what the -wal holds.
    auto alone = SessionDb::open_read_only(f, SessionDb::ReadAccess::immutable);
    EXPECT_FALSE(alone.ok() && alone->attempts().ok() && alone->attempts()->size() == 3u);
  }
  {
    auto db = SessionDb::open_read_only(f, SessionDb::ReadAccess::snapshot);
    ASSERT_TRUE(db.ok()) << db.error().to_string();
    EXPECT_EQ(db->attempts()->size(), 3u);
    EXPECT_EQ(names_in(ro), (std::set<std::string>{"s.sqlite", "s.sqlite-wal"}));
  }
  // automatic: the snapshot in a read-only folder; root can write there, so it
  // shares the WAL index instead. Either way every attempt is there.
  auto db = SessionDb::open_read_only(f);
  ASSERT_TRUE(db.ok()) << db.error().to_string();
  EXPECT_EQ(db->attempts()->size(), 3u);
  if (geteuid() != 0) {
    EXPECT_EQ(names_in(ro), (std::set<std::string>{"s.sqlite", "s.sqlite-wal"}));
  }
}

namespace {

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

bool exec_ok(sqlite3* db, const std::string& sql) {
  char* msg = nullptr;
  const int rc = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &msg);
  if (msg) ADD_FAILURE() << msg;
  sqlite3_free(msg);
  return rc == SQLITE_OK;
}

// An attempt row as schema version 1 stored it (no responder column).
std::string v1_attempt(int trial, const std::string& outcome, const std::string& method) {
  const bool answered = outcome == "answered";
  return "INSERT INTO attempt (session_uuid, practice, trial, attempt, slot, top_left, top_right, bottom_left,"
         " bottom_right, phase_top_left, phase_top_right, phase_bottom_left, phase_bottom_right, outcome, chosen_1,"
         " chosen_2, input_method, ended_at) VALUES ('u1', 0, " + std::to_string(trial) + ", 1, " +
         std::to_string(trial) + ", 'M1', 'M2', 'F1', 'F2', 0, 0, 0, 0, '" + outcome + "', " +
         (answered ? "'M1', 'M2', '" + method + "'" : "NULL, NULL, NULL") + ", 'now');";
}

}  // namespace

// A file of schema version 1 (before attempt.responder), written with the
// version-1 migration itself: it opens read-only without being changed, its
// attempts get a responder (a person's session resumed with --simulate shows
// as mixed), and opening it for appending migrates it on disk.
TEST(SessionDbMigration, Version1FileOpensWithRespondersDerived) {
  TempDir t;
  const std::string f = t.file("v1.sqlite");
  {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(f.c_str(), &db), SQLITE_OK);
    ASSERT_TRUE(exec_ok(db, read_text(PLM_SOURCE_DIR "/schema/migrations/001_initial.sql")));
    ASSERT_TRUE(exec_ok(db, "INSERT INTO session (uuid, participant, started_at, status, seed, design, config, mode,"
                            " software_version, stimulus_set_name, stimulus_set_hash, walkers) VALUES ('u1', 'P',"
                            " 'now', 'aborted', 1, 'random', '{}', 'window', 'old', 'default21', 'h', '[]');"));
    ASSERT_TRUE(exec_ok(db, v1_attempt(1, "answered", "mouse") + v1_attempt(2, "timeout", "") +
                                v1_attempt(3, "answered", "simulated") + "PRAGMA user_version=1;"));
    sqlite3_close(db);
  }
  const std::string before = read_text(f);
  {
    auto db = SessionDb::open_read_only(f);
    ASSERT_TRUE(db.ok()) << db.error().to_string();
    EXPECT_EQ(db->schema_version(), latest_schema_version());
    const auto a = *db->attempts();
    ASSERT_EQ(a.size(), 3u);
    EXPECT_EQ(a[0].responder, "person");
    EXPECT_EQ(a[1].responder, "person");
    EXPECT_EQ(a[2].responder, "simulated");
    EXPECT_EQ(db->session()->responders, (std::vector<std::string>{"person", "simulated"}));
  }
  EXPECT_EQ(read_text(f), before);
  {
    auto db = SessionDb::open_for_append(f);
    ASSERT_TRUE(db.ok()) << db.error().to_string();
    AttemptRecord next = make_attempt(4, 1, Outcome::answered);
    next.responder = "simulated";
    ASSERT_TRUE(db->append_attempt(next).ok());
  }
  auto db = SessionDb::open_read_only(f);
  EXPECT_EQ(db->schema_version(), latest_schema_version());
  EXPECT_EQ(db->attempts()->back().responder, "simulated");
}

// Schema version 3 (003_counterbalancing.sql): the session records the
// participant's place in a counterbalanced study; with the demographics, it
// is written, read back, set later (the window form) and kept by a merge.
TEST(SessionDbMigration, CounterbalancingAndDemographicsRoundTripAndMerge) {
  TempDir t;
  SessionInfo info = make_info("P07");
  info.participant_index = 6;
  info.counterbalancing = "latin_square";
  info.study_seed = 2024;
  info.plan_seed = 9007199254740993LL;  // beyond a double's integers: stored as an integer
  info.position_rotation = 2;
  {
    auto db = SessionDb::create(t.file("s.sqlite"), info, make_plan(2));
    ASSERT_TRUE(db.ok()) << db.error().to_string();
    EXPECT_GE(db->schema_version(), 3);
    ASSERT_TRUE(db->set_demographics(R"({"age":31,"handedness":"left"})").ok());
  }
  auto db = SessionDb::open_read_only(t.file("s.sqlite"));
  ASSERT_TRUE(db.ok()) << db.error().to_string();
  const SessionInfo s = *db->session();
  EXPECT_EQ(s.participant_index, 6);
  EXPECT_EQ(s.counterbalancing, "latin_square");
  EXPECT_EQ(s.study_seed, 2024);
  EXPECT_EQ(s.plan_seed, 9007199254740993LL);
  EXPECT_EQ(s.position_rotation, 2);
  EXPECT_EQ(s.demographics_json, R"({"age":31,"handedness":"left"})");
  auto merged = SessionDb::create_empty(t.file("merged.sqlite"));
  ASSERT_TRUE(merged.ok());
  ASSERT_TRUE(db->copy_into(*merged).ok());
  const SessionInfo m = *merged->session(info.uuid);
  EXPECT_EQ(m.participant_index, 6);
  EXPECT_EQ(m.plan_seed, 9007199254740993LL);
  EXPECT_EQ(m.position_rotation, 2);
  EXPECT_EQ(m.demographics_json, s.demographics_json);
  // A session that was not counterbalanced has none of it.
  SessionInfo plain = make_info("P08");
  ASSERT_TRUE(SessionDb::create(t.file("p.sqlite"), plain, make_plan(1)).ok());
  const SessionInfo q = *SessionDb::open_read_only(t.file("p.sqlite"))->session();
  EXPECT_FALSE(q.participant_index.has_value());
  EXPECT_EQ(q.counterbalancing, "");
  EXPECT_FALSE(q.study_seed.has_value());
  EXPECT_FALSE(q.position_rotation.has_value());
  // The columns refuse what no session can hold.
  SessionInfo bad = make_info("P09");
  bad.position_rotation = 4;
  auto refused = SessionDb::create(t.file("bad.sqlite"), bad, make_plan(1));
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().message.find("CHECK"), std::string::npos) << refused.error().to_string();
  EXPECT_FALSE(fs::exists(t.file("bad.sqlite")));
}

// A file of schema version 2 (before counterbalancing) opens read-only
// unchanged, its session without a place; appending migrates it on disk.
TEST(SessionDbMigration, Version2FileOpensWithoutCounterbalancing) {
  TempDir t;
  const std::string f = t.file("v2.sqlite");
  {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(f.c_str(), &db), SQLITE_OK);
    ASSERT_TRUE(exec_ok(db, read_text(PLM_SOURCE_DIR "/schema/migrations/001_initial.sql")));
    ASSERT_TRUE(exec_ok(db, read_text(PLM_SOURCE_DIR "/schema/migrations/002_attempt_responder.sql")));
    ASSERT_TRUE(exec_ok(db, "INSERT INTO session (uuid, participant, demographics, started_at, status, seed, design,"
                            " config, mode, software_version, stimulus_set_name, stimulus_set_hash, walkers) VALUES"
                            " ('u2', 'P', '{\"age\":40}', 'now', 'completed', 1, 'random', '{}', 'headless', 'old',"
                            " 'default21', 'h', '[]'); PRAGMA user_version=2;"));
    sqlite3_close(db);
  }
  const std::string before = read_text(f);
  {
    auto db = SessionDb::open_read_only(f);
    ASSERT_TRUE(db.ok()) << db.error().to_string();
    const SessionInfo s = *db->session();
    EXPECT_FALSE(s.participant_index.has_value());
    EXPECT_EQ(s.counterbalancing, "");
    EXPECT_EQ(s.demographics_json, R"({"age":40})");
  }
  EXPECT_EQ(read_text(f), before);
  ASSERT_TRUE(SessionDb::open_for_append(f).ok());
  EXPECT_EQ(SessionDb::open_read_only(f)->schema_version(), latest_schema_version());
}

// Every committed write is checkpointed: the file alone, copied while the
// writer is still connected (a crash), holds the session and every attempt.
TEST(SessionDbCheckpoint, FileAloneHoldsEveryCommittedAttempt) {
  TempDir t;
  auto writer = SessionDb::create(t.file("s.sqlite"), make_info("P"), make_plan(3));
  ASSERT_TRUE(writer.ok());
  for (int k = 1; k <= 3; ++k) ASSERT_TRUE(writer->append_attempt(make_attempt(k, 1, Outcome::answered)).ok());
  ASSERT_TRUE(fs::exists(t.file("s.sqlite-wal")));
  fs::create_directories(t.dir / "copy");
  const std::string copy = (t.dir / "copy" / "s.sqlite").string();
  fs::copy_file(t.file("s.sqlite"), copy);
  auto db = SessionDb::open_read_only(copy, SessionDb::ReadAccess::immutable);
  ASSERT_TRUE(db.ok()) << db.error().to_string();
  EXPECT_EQ(db->attempts()->size(), 3u);
  EXPECT_EQ(db->plan()->size(), 4u);
}

// A file whose data is all in its -wal, copied without it: the error says
// that the -wal is missing (not just "no tables").
TEST(SessionDbCheckpoint, FileWithoutItsWalSaysTheWalIsMissing) {
  TempDir t;
  const std::string f = t.file("s.sqlite");
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(f.c_str(), &db), SQLITE_OK);
  ASSERT_TRUE(exec_ok(db, "PRAGMA journal_mode=WAL; PRAGMA wal_autocheckpoint=0;"
                          "CREATE TABLE session (uuid TEXT); PRAGMA user_version=1;"));
  fs::create_directories(t.dir / "copy");
  const std::string copy = (t.dir / "copy" / "s.sqlite").string();
  fs::copy_file(f, copy);
  sqlite3_close(db);
  auto r = SessionDb::open_read_only(copy);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("s.sqlite-wal, which is missing"), std::string::npos) << r.error().to_string();
  // The control: an empty file (never in WAL mode) is only "not a plm session database".
  std::ofstream(t.file("plain.sqlite")).close();
  auto plain = SessionDb::open_read_only(t.file("plain.sqlite"));
  ASSERT_FALSE(plain.ok());
  EXPECT_EQ(plain.error().message.find("missing"), std::string::npos);
}
