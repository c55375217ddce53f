// plm-serve with --db postgresql://...: the real executable against a
// throw-away PostgreSQL cluster the test starts (tests/common/pg_cluster.h),
// driven over HTTP by the lab's simulated observers, as with a folder;
// plm-analyze reads the database directly and converts it to session files.
// Skipped where PostgreSQL's server binaries are not installed.
#include <gtest/gtest.h>

#include <set>

#include "pg_cluster.h"
#include "schema/pg_session_db.h"
#include "schema/session_db.h"
#include "stimuli/procedural_walker.h"
// Last: httplib.h (through the harness) must come after every Eigen header.
#include "serve_harness.h"

namespace {

using namespace serve_test;
using plm::schema::AttemptRecord;


// A fixed seed: the same participant gets the same screens on every server.
std::string seeded_study(const std::string& dir, int trials = 63) { return write_study(dir, trials, "\"seed\": 7, "); }

std::vector<std::string> pg_serve_args(const std::string& db, const std::string& study) {
  return {"--stimuli", "default21", "--config", study, "--db", db, "--threads", "32"};
}

class PgServe : public ::testing::Test {
 protected:
  void SetUp() override {
    if (auto why = cluster_.start(); !why.empty()) GTEST_SKIP() << why;
    url_ = cluster_.url();
  }
  plm::test::PgCluster cluster_;
  std::string url_;
};

// The session of `participant` in the database, read back through the schema layer.
struct Recorded {
  plm::schema::SessionInfo info;
  std::vector<AttemptRecord> attempts;
  std::vector<plm::schema::EventRecord> events;
};

std::optional<Recorded> recorded(const std::string& url, const std::string& participant) {
  auto db = plm::schema::PgSessionDb::open_read_only(url);
  EXPECT_TRUE(db) << db.error().to_string();
  if (!db) return std::nullopt;
  const auto uuids = db->session_uuids();
  if (!uuids) return std::nullopt;
  for (const std::string& u : *uuids) {
    auto info = db->session(u);
    if (info && info->participant == participant) return Recorded{*info, *db->attempts(u), *db->events(u)};
  }
  return std::nullopt;
}

// Every acknowledged attempt is recorded with the answer the client got, and no attempt twice.
void expect_recorded_once(const std::vector<Acknowledged>& acked, const std::vector<AttemptRecord>& rec) {
  std::set<std::tuple<bool, int, int>> keys;
  for (const auto& r : rec) EXPECT_TRUE(keys.insert({r.practice, r.trial, r.attempt}).second) << "twice: " << r.trial;
  for (const auto& a : acked) {
    bool found = false;
    for (const auto& r : rec)
      if (r.practice == a.practice && r.trial == a.trial && r.attempt == a.attempt) {
        found = true;
        EXPECT_EQ(plm::schema::to_string(r.outcome), a.outcome);
        EXPECT_EQ(r.chosen_1, a.chosen_1);
        EXPECT_EQ(r.chosen_2, a.chosen_2);
      }
    EXPECT_TRUE(found) << "acknowledged trial " << a.trial << " attempt " << a.attempt << " not in the database";
  }
}

struct ToolRun {
  int code;
  std::string out, err;
};

ToolRun run_analyze(const std::vector<std::string>& args, const std::string& dir) {
  static int n = 0;
  const std::string out = dir + "/analyze-" + std::to_string(++n) + ".out", err = dir + "/analyze-" + std::to_string(n) + ".err";
  const int code = proc::wait_exit(proc::spawn(analyze_exe(), args, out, err));
  return {code, read_file(out), read_file(err)};
}

// The matrices of an analysis (the parts that come from the answers, not the provenance).
nlohmann::json matrices(const std::string& out_dir) {
  const auto j = nlohmann::json::parse(read_file(out_dir + "/matrix.json"), nullptr, false);
  if (j.is_discarded()) return nullptr;
  return {{"walkers", j["walkers"]}, {"difference", j["difference"]}, {"shown", j["shown"]}, {"chosen", j["chosen"]},
          {"triangle_inequality", j["triangle_inequality"]}, {"pca", j["pca"]}, {"kmeans", j["kmeans"]}};
}

size_t lines(const std::string& s) { return size_t(std::count(s.begin(), s.end(), '\n')); }

TEST_F(PgServe, SessionsRunCreateAnswerResumeAndCompletedIsRefused) {
  const std::string dir = temp_dir("pg-session");
  ServerProcess server(dir, pg_serve_args(url_, seeded_study(dir)));
  ASSERT_TRUE(server.start()) << server.stderr_text();
  EXPECT_NE(server.stdout_text().find("sessions in postgresql:///plm?host="), std::string::npos) << server.stdout_text();
  int port = server.port();
  SimulatedParticipant p("P01", style_observer(11), port);
  ASSERT_TRUE(p.run(25));
  auto mid = recorded(url_, "P01");
  ASSERT_TRUE(mid);
  EXPECT_EQ(mid->info.status, plm::schema::SessionStatus::running);
  EXPECT_EQ(mid->attempts.size(), p.acknowledged().size());

  // Stopped and started again: the participant's session resumes where it stopped.
  EXPECT_EQ(server.kill_now(SIGTERM), 0);
  EXPECT_EQ(recorded(url_, "P01")->info.status, plm::schema::SessionStatus::aborted);
  ASSERT_TRUE(server.start()) << server.stderr_text();
  port = server.port();
  ASSERT_TRUE(p.run()) << p.end_screen().dump();
  EXPECT_EQ(p.end_screen()["status"], "completed");
  EXPECT_EQ(p.duplicates_seen(), 0);

  auto done = recorded(url_, "P01");
  ASSERT_TRUE(done);
  EXPECT_EQ(done->info.status, plm::schema::SessionStatus::completed);
  EXPECT_EQ(done->info.mode, "online");
  EXPECT_EQ(done->info.stimulus_set_hash, default21_set().hash);
  EXPECT_EQ(done->info.gl_vendor, "browser");
  EXPECT_EQ(answered_trials(done->attempts), 63);
  EXPECT_EQ(done->attempts.size(), p.acknowledged().size());
  expect_recorded_once(p.acknowledged(), done->attempts);
  int online_ids = 0, stops = 0;
  for (const auto& e : done->events) {
    online_ids += e.kind == "online_ids";
    stops += e.kind == "server_stop";
  }
  EXPECT_EQ(online_ids, 1);
  EXPECT_EQ(stops, 1);

  HttpReply again = post(port, "/api/v1/sessions", {{"participant", "P01"}});
  EXPECT_EQ(again.status, 409);
  EXPECT_EQ(again.body["error"], "completed");
  EXPECT_EQ(again.body["completion"]["code"], "C0MPL3TE");
  EXPECT_EQ(answered_trials(recorded(url_, "P01")->attempts), 63);
  // No per-session CSV lands anywhere (there is no folder): not in the working folder either.
  EXPECT_FALSE(fs::exists("postgresql:"));
  EXPECT_EQ(server.kill_now(SIGTERM), 0);
  fs::remove_all(dir);
}

TEST_F(PgServe, KillNineMidSessionKeepsEveryAcknowledgedAttemptOnce) {
  const std::string dir = temp_dir("pg-kill9");
  ServerProcess server(dir, pg_serve_args(url_, seeded_study(dir)));
  ASSERT_TRUE(server.start()) << server.stderr_text();
  const int port = server.port();
  std::vector<std::unique_ptr<SimulatedParticipant>> ps;
  for (int i = 0; i < 3; ++i) {
    ps.push_back(std::make_unique<SimulatedParticipant>("K" + std::to_string(i), style_observer(100 + i), port));
    ASSERT_TRUE(ps.back()->run(20));
  }
  EXPECT_EQ(server.kill_now(SIGKILL), 128 + SIGKILL);
  // Every acknowledged attempt is in the database at the moment of the kill.
  for (size_t i = 0; i < ps.size(); ++i)
    expect_recorded_once(ps[i]->acknowledged(), recorded(url_, "K" + std::to_string(i))->attempts);
  std::vector<std::thread> threads;
  std::atomic<int> ok{0};
  for (auto& p : ps) {
    p->set_pause_ms(10);
    threads.emplace_back([&, q = p.get()] { ok += q->run(); });
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  ASSERT_TRUE(server.start()) << server.stderr_text();
  ASSERT_EQ(server.port(), port);
  EXPECT_TRUE(proc::poll_until([&] { auto r = recorded(url_, "K0"); return r && answered_trials(r->attempts) >= 30; }, 30));
  EXPECT_EQ(server.kill_now(SIGKILL), 128 + SIGKILL);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  ASSERT_TRUE(server.start()) << server.stderr_text();
  for (auto& t : threads) t.join();
  EXPECT_EQ(ok.load(), 3);
  for (int i = 0; i < 3; ++i) {
    const auto& p = *ps[size_t(i)];
    auto r = recorded(url_, "K" + std::to_string(i));
    ASSERT_TRUE(r);
    EXPECT_EQ(p.end_screen()["status"], "completed");
    EXPECT_EQ(answered_trials(r->attempts), 63);
    EXPECT_EQ(p.duplicates_seen(), 0);
    EXPECT_GT(p.retries(), 0);
    expect_recorded_once(p.acknowledged(), r->attempts);
    int crashes = 0;
    for (const auto& e : r->events) crashes += e.kind == "crashed";
    EXPECT_GE(crashes, 1);
    EXPECT_LE(crashes, 2);
  }
  server.kill_now(SIGTERM);
  fs::remove_all(dir);
}

// PostgreSQL restarted under a running session (its connection and lock are
// gone): the next write connects again, takes the lock again, and the session
// goes on with nothing lost or doubled.
TEST_F(PgServe, ADatabaseRestartMidSessionIsReconnectedAndLosesNothing) {
  const std::string dir = temp_dir("pg-restart");
  ServerProcess server(dir, pg_serve_args(url_, seeded_study(dir)));
  ASSERT_TRUE(server.start()) << server.stderr_text();
  SimulatedParticipant p("R01", style_observer(21), server.port());
  ASSERT_TRUE(p.run(15));
  ASSERT_TRUE(cluster_.restart());
  ASSERT_TRUE(p.run()) << p.end_screen().dump();
  EXPECT_EQ(p.end_screen()["status"], "completed");
  auto r = recorded(url_, "R01");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->info.status, plm::schema::SessionStatus::completed);
  EXPECT_EQ(answered_trials(r->attempts), 63);
  EXPECT_EQ(r->attempts.size(), p.acknowledged().size());
  expect_recorded_once(p.acknowledged(), r->attempts);
  server.kill_now(SIGTERM);
  fs::remove_all(dir);
}

TEST_F(PgServe, TwoServersOnOneDatabaseNeverRunOneParticipantTwice) {
  const std::string dir = temp_dir("pg-two");
  const std::string study = seeded_study(dir);
  ServerProcess a(dir + "/a", pg_serve_args(url_, study)), b(dir + "/b", pg_serve_args(url_, study));
  fs::create_directories(dir + "/a");
  fs::create_directories(dir + "/b");
  ASSERT_TRUE(a.start()) << a.stderr_text();
  ASSERT_TRUE(b.start()) << b.stderr_text();
  HttpReply on_a = post(a.port(), "/api/v1/sessions", {{"participant", "P01"}});
  EXPECT_EQ(on_a.status, 201) << on_a.body.dump();
  HttpReply on_b = post(b.port(), "/api/v1/sessions", {{"participant", "P01"}});
  EXPECT_EQ(on_b.status, 409) << on_b.body.dump();
  EXPECT_EQ(on_b.body["error"], "locked");
  // Another participant runs on the second server meanwhile.
  SimulatedParticipant other("P02", style_observer(5), b.port());
  ASSERT_TRUE(other.run(5));
  EXPECT_EQ(post(a.port(), "/api/v1/sessions", {{"participant", "P02"}}).status, 409);
  // The first server dies: its connection closes and the participant is free for the second.
  EXPECT_EQ(a.kill_now(SIGKILL), 128 + SIGKILL);
  HttpReply moved;
  EXPECT_TRUE(proc::poll_until([&] {
    moved = post(b.port(), "/api/v1/sessions", {{"participant", "P01"}});
    return moved.status == 200;
  }, 10)) << moved.body.dump();
  EXPECT_EQ(moved.body["resumed"], true);
  auto r = recorded(url_, "P01");
  ASSERT_TRUE(r);
  int crashes = 0;
  for (const auto& e : r->events) crashes += e.kind == "crashed";
  EXPECT_EQ(crashes, 1);
  b.kill_now(SIGTERM);
  fs::remove_all(dir);
}

TEST_F(PgServe, PlmAnalyzeOnTheDatabaseEqualsTheSameSessionsInAFolder) {
  const std::string dir = temp_dir("pg-analyze");
  const std::string study = seeded_study(dir);
  fs::create_directories(dir + "/f");
  fs::create_directories(dir + "/p");
  ServerProcess folder(dir + "/f", pg_serve_args(dir + "/sessions", study)), pg(dir + "/p", pg_serve_args(url_, study));
  ASSERT_TRUE(folder.start()) << folder.stderr_text();
  ASSERT_TRUE(pg.start()) << pg.stderr_text();
  // The same simulated participants (same ids, same observer seeds) on both servers.
  const int fport = folder.port(), pport = pg.port();
  for (int i = 0; i < 4; ++i) {
    SimulatedParticipant on_folder("A" + std::to_string(i), style_observer(300 + i), fport);
    SimulatedParticipant on_pg("A" + std::to_string(i), style_observer(300 + i), pport);
    ASSERT_TRUE(on_folder.run());
    ASSERT_TRUE(on_pg.run());
    ASSERT_EQ(on_pg.end_screen()["status"], "completed");
  }
  folder.kill_now(SIGTERM);
  pg.kill_now(SIGTERM);

  const ToolRun from_files = run_analyze({dir + "/sessions", "--out", dir + "/out-files"}, dir);
  ASSERT_EQ(from_files.code, 0) << from_files.err;
  const ToolRun from_db = run_analyze({url_, "--out", dir + "/out-db"}, dir);
  ASSERT_EQ(from_db.code, 0) << from_db.err;
  const nlohmann::json m = matrices(dir + "/out-files");
  ASSERT_FALSE(m.is_null());
  EXPECT_EQ(matrices(dir + "/out-db"), m);
  EXPECT_EQ(read_file(dir + "/out-db/difference.csv"), read_file(dir + "/out-files/difference.csv"));
  EXPECT_EQ(read_file(dir + "/out-db/shown.csv"), read_file(dir + "/out-files/shown.csv"));
  // The answers really differ between participants: the matrix is not trivially equal.
  EXPECT_GT(m["shown"][0][1].get<int>() + m["shown"][0][2].get<int>(), 0);

  // export: one lab-format file per session, which plm-analyze reads with the same result.
  const ToolRun exported = run_analyze({"export", url_, "--out", dir + "/exported"}, dir);
  ASSERT_EQ(exported.code, 0) << exported.err;
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(fs::exists(dir + "/exported/A" + std::to_string(i) + ".sqlite"));
  const ToolRun from_export = run_analyze({dir + "/exported", "--out", dir + "/out-export"}, dir);
  ASSERT_EQ(from_export.code, 0) << from_export.err;
  EXPECT_EQ(matrices(dir + "/out-export"), m);
  // A second export into the same folder refuses to overwrite.
  const ToolRun twice = run_analyze({"export", url_, "--out", dir + "/exported"}, dir);
  EXPECT_EQ(twice.code, 2);
  EXPECT_NE(twice.err.find("already exists"), std::string::npos) << twice.err;
  // merge: one file holding every session; the trial table of the database equals the files'.
  ASSERT_EQ(run_analyze({"merge", url_, "--out", dir + "/all.sqlite"}, dir).code, 0);
  const ToolRun from_merged = run_analyze({dir + "/all.sqlite", "--out", dir + "/out-merged"}, dir);
  ASSERT_EQ(from_merged.code, 0) << from_merged.err;
  EXPECT_EQ(matrices(dir + "/out-merged"), m);
  ASSERT_EQ(run_analyze({"export", url_, "--csv", dir + "/db.csv"}, dir).code, 0);
  ASSERT_EQ(run_analyze({"export", dir + "/exported", "--csv", dir + "/files.csv"}, dir).code, 0);
  EXPECT_EQ(lines(read_file(dir + "/db.csv")), lines(read_file(dir + "/files.csv")));
  EXPECT_EQ(read_file(dir + "/db.csv"), read_file(dir + "/files.csv"));
  fs::remove_all(dir);
}

TEST_F(PgServe, BadUrlsUnreachableServersAndMissingSchemaExitTwoNamingTheMaskedUrl) {
  const std::string dir = temp_dir("pg-bad");
  const std::string study = seeded_study(dir);
  ASSERT_TRUE(cluster_.create_database("empty"));
  const std::string nodb = "postgresql://plm:s3cret@/nosuchdb?host=" + cluster_.folder() + "&port=1";
  const std::string unreachable = "postgresql://plm:s3cret@/plm?host=" + dir;
  auto expect_one_line = [](const ToolRun& r, const std::string& needle) {
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_EQ(lines(r.err), 1u) << r.err;
    EXPECT_EQ(r.err.find("s3cret"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
  };
  for (const std::string& url : {nodb, unreachable}) {
    const ToolRun analyze = run_analyze({url, "--out", dir + "/out"}, dir);
    expect_one_line(analyze, "postgresql://plm:***@/");
    EXPECT_NE(analyze.err.find("cannot connect"), std::string::npos) << analyze.err;
    expect_one_line(run_analyze({"export", url, "--out", dir + "/x"}, dir), "cannot connect");
  }
  const ToolRun empty = run_analyze({cluster_.url("empty"), "--out", dir + "/out"}, dir);
  expect_one_line(empty, "no plm session tables");
  EXPECT_NE(empty.err.find("/empty?host="), std::string::npos) << empty.err;
  EXPECT_FALSE(fs::exists(dir + "/out/matrix.json"));
  // plm-serve refuses before it listens, with the same kind of line.
  ServerProcess server(dir, pg_serve_args(nodb, study));
  EXPECT_FALSE(server.start());
  const std::string err = server.stderr_text();
  EXPECT_EQ(server.kill_now(SIGKILL), -1);
  EXPECT_EQ(lines(err), 1u) << err;
  EXPECT_NE(err.find("--db postgresql://plm:***@/nosuchdb"), std::string::npos) << err;
  EXPECT_EQ(err.find("s3cret"), std::string::npos) << err;
  fs::remove_all(dir);
}

int answered_of(const SimulatedParticipant& p) {
  int n = 0;
  for (const auto& a : p.acknowledged()) n += !a.practice && a.outcome == "answered";
  return n;
}

// The admin endpoints on a database: progress counts the sessions of earlier
// runs (read from the database at start, as a folder's files are), and the
// download is the participant's session as one lab-format file.
TEST_F(PgServe, AdminProgressCountsEarlierRunsAndTheDownloadIsALabFile) {
  const std::string dir = temp_dir("pg-admin");
  const std::string token = "pg-admin-token-0123456789abcdef";
  write_file(dir + "/admin.token", token + "\n");
  auto args = pg_serve_args(url_, seeded_study(dir, 5));
  args.insert(args.end(), {"--admin-token-file", dir + "/admin.token"});
  ServerProcess server(dir, args);
  ASSERT_TRUE(server.start()) << server.stderr_text();
  SimulatedParticipant done("P01", style_observer(3), server.port()), half("P02", style_observer(4), server.port());
  ASSERT_TRUE(done.run());
  ASSERT_TRUE(half.run(2));
  EXPECT_EQ(server.kill_now(SIGTERM), 0);

  ASSERT_TRUE(server.start()) << server.stderr_text();
  const httplib::Headers auth{{"Authorization", "Bearer " + token}};
  HttpReply prog = get(server.port(), "/api/v1/admin/progress", auth);
  ASSERT_EQ(prog.status, 200);
  EXPECT_EQ(prog.body["sessions"]["started"], 2) << prog.body.dump();
  EXPECT_EQ(prog.body["sessions"]["completed"], 1) << prog.body.dump();
  EXPECT_EQ(prog.body["sessions"]["aborted"], 1) << prog.body.dump();
  EXPECT_EQ(prog.body["trials"]["answered"], 5 + answered_of(half)) << prog.body.dump();

  auto c = client(server.port());
  auto r = c.Get("/api/v1/admin/sessions/P02", auth);
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200) << r->body;
  const std::string file = dir + "/P02-download.sqlite";
  write_file(file, r->body);
  auto copy = plm::schema::SessionDb::open_read_only(file);
  ASSERT_TRUE(copy) << copy.error().to_string();
  EXPECT_EQ(copy->session()->participant, "P02");
  expect_recorded_once(half.acknowledged(), *copy->attempts());
  EXPECT_EQ(copy->attempts()->size(), half.acknowledged().size());
  // Unknown participants and a missing token, as with a folder.
  EXPECT_EQ(c.Get("/api/v1/admin/sessions/P99", auth)->status, 404);
  EXPECT_EQ(c.Get("/api/v1/admin/sessions/P02")->status, 401);
  fs::remove_all(dir);
}

}  // namespace
