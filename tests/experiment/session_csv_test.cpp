// The per-session CSV beside a completed session's database: written after a
// headless session, byte for byte the tidy export plm-analyze makes of that
// database, not written for an aborted session (until it is resumed to
// completion) nor when the configuration turns it off.
#include "experiment/session_csv.h"

#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <thread>

#include "lab_helpers.h"
#include "schema/tidy_trials.h"

namespace fs = std::filesystem;
using plm::experiment::session_csv_path;

namespace {

// `plm-analyze export DB --csv OUT`, and OUT's text.
std::string exported(const lab::TempDir& t, const std::string& db) {
  const std::string out = t.file("export-" + fs::path(db).stem().string() + ".csv");
  lab::Exec e = lab::analyze(t, {"export", db, "--csv", out});
  EXPECT_EQ(e.code, 0) << e.err;
  return lab::slurp(out);
}

std::string first_line(const std::string& s) { return s.substr(0, s.find('\n')); }

}  // namespace

TEST(SessionCsv, PathBesideTheDatabase) {
  EXPECT_EQ(session_csv_path("P01.sqlite"), "P01.csv");
  EXPECT_EQ(session_csv_path("/data/study 1/P01.v2.sqlite"), "/data/study 1/P01.v2.csv");
  EXPECT_EQ(session_csv_path("P01"), "P01.csv");
  EXPECT_EQ(session_csv_path("P01.csv"), "P01.csv.csv");  // never the database itself
}

TEST(SessionCsv, CompletedSessionWritesTheTidyExportBesideItsDatabase) {
  lab::TempDir t;
  const std::string study = t.write("study.json", R"({"trials": 6, "practice_trials": 1})");
  const std::string demo = t.write("demo.json", R"({"age": 29, "gender": "prefer not to say", "vision": "corrected-to-normal"})");
  // Some timeouts, so that the table has rows with empty times.
  const std::string obs = t.write("obs.json", R"({"truth": {"kind": "style"}, "timeout_rate": 0.3, "seed": 4})");
  const std::string db = t.file("P01.sqlite");
  lab::Exec r = lab::experiment(t, {"--participant", "P01", "--db", db, "--config", study, "--headless", "--simulate", obs,
                                    "--demographics", demo});
  ASSERT_EQ(r.code, 0) << r.err;
  ASSERT_TRUE(fs::exists(t.file("P01.csv"))) << r.out;
  EXPECT_NE(r.out.find("-> " + t.file("P01.csv")), std::string::npos) << r.out;
  const std::string csv = lab::slurp(t.file("P01.csv"));
  EXPECT_EQ(csv, exported(t, db));
  // The contract's columns first, then the demographic columns.
  EXPECT_EQ(first_line(csv), std::string(plm::schema::kTidyColumns) +
                                 ",practice,session_status,input_method,demo_age,demo_gender,demo_handedness,demo_vision");
  auto attempts = *plm::schema::SessionDb::open_read_only(db)->attempts();
  EXPECT_EQ(lab::lines(csv), 1 + int(attempts.size()));
  int timeouts = 0;
  for (const auto& a : attempts) timeouts += a.outcome == plm::schema::Outcome::timeout;
  EXPECT_GT(timeouts, 0);
  EXPECT_NE(csv.find(",completed,simulated,29,prefer not to say,,corrected-to-normal\n"), std::string::npos) << csv;
  // No temporary file is left beside it.
  for (const auto& e : fs::directory_iterator(t.dir))
    EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
}

// Aborted by a signal: no CSV (the session is not over); resumed to the end:
// the CSV is written, and holds every attempt of both runs.
TEST(SessionCsv, AbortedSessionHasNoCsvUntilResumedToCompletion) {
  lab::TempDir t;
  const std::string study = t.write("study.json", R"({"trials": 40})");
  const std::string obs = lab::punctual_observer(t);
  const std::string db = t.file("S.sqlite");
  const pid_t pid = lab::start(t, lab::kExperiment,
                               {"--participant", "S", "--db", db, "--config", study, "--headless", "--simulate", obs,
                                "--realtime", "--time-scale", "20"},
                               "s");
  ASSERT_TRUE(proc::poll_until([&] { return fs::exists(db); }, 60));
  std::this_thread::sleep_for(std::chrono::milliseconds(400));
  kill(pid, SIGTERM);
  lab::Exec s = lab::finish(t, pid, "s");
  ASSERT_EQ(s.code, 3) << s.err;
  EXPECT_FALSE(fs::exists(t.file("S.csv")));
  lab::Exec r = lab::experiment(t, {"--db", db, "--headless", "--simulate", obs, "--resume"});
  ASSERT_EQ(r.code, 0) << r.err;
  ASSERT_TRUE(fs::exists(t.file("S.csv")));
  const std::string csv = lab::slurp(t.file("S.csv"));
  EXPECT_EQ(csv, exported(t, db));
  EXPECT_EQ(lab::lines(csv), 1 + int(plm::schema::SessionDb::open_read_only(db)->attempts()->size()));
}

TEST(SessionCsv, TurnedOffOrAnExistingFileIsMovedAside) {
  lab::TempDir t;
  const std::string obs = lab::punctual_observer(t);
  const std::string off = t.write("off.json", R"({"trials": 2, "session_csv": false})");
  lab::Exec a = lab::experiment(t, {"--participant", "A", "--db", t.file("A.sqlite"), "--config", off, "--headless",
                                    "--simulate", obs});
  ASSERT_EQ(a.code, 0) << a.err;
  EXPECT_FALSE(fs::exists(t.file("A.csv")));
  // A file already at the CSV's path is kept under another name, never overwritten.
  const std::string on = t.write("on.json", R"({"trials": 2})");
  t.write("B.csv", "a lab's own notes\n");
  lab::Exec b = lab::experiment(t, {"--participant", "B", "--db", t.file("B.sqlite"), "--config", on, "--headless",
                                    "--simulate", obs});
  ASSERT_EQ(b.code, 0) << b.err;
  EXPECT_EQ(lab::lines(b.err), 1) << b.err;
  EXPECT_NE(b.err.find("moved the old " + t.file("B.csv") + " aside"), std::string::npos) << b.err;
  EXPECT_EQ(lab::slurp(t.file("B.csv")), exported(t, t.file("B.sqlite")));
  int kept = 0;
  for (const auto& e : fs::directory_iterator(t.dir))
    if (e.path().filename().string().rfind("B.csv.bak-", 0) == 0) kept += lab::slurp(e.path().string()) == "a lab's own notes\n";
  EXPECT_EQ(kept, 1);
}
