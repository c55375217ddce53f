// plm-experiment in a real window, as a lab runs it: the executable on an X
// server of the test's own (Xvfb, Mesa's software OpenGL), answered by a
// simulated observer through the window's input path. The server can then be
// killed mid-session like a crashing display server.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "process.h"
#include "schema/session_db.h"

namespace fs = std::filesystem;
using namespace plm::schema;

namespace {

const std::string kExe = PLM_BINARY_DIR "/experiment/plm-experiment";
using plm_test::slurp;
using plm_test::TempDir;
using proc::on_display;
using proc::Xvfb;

std::string quick_observer(const TempDir& t) {
  return t.write("observer.json", R"({"truth": {"kind": "style"}, "noise_sd": 0.1, "lapse_rate": 0,
    "rt_log_mean": -0.35, "rt_log_sd": 0.2, "timeout_rate": 0, "seed": 3})");
}

std::string short_study(const TempDir& t, int trials) {
  return t.write("study.json", R"({"trials": )" + std::to_string(trials) +
                                   R"(, "fixation_s": 0.3, "window_width": 480, "window_height": 270})");
}

int answered_in(const std::string& db) {
  auto d = SessionDb::open_read_only(db);
  if (!d.ok()) return 0;
  auto a = d->attempts();
  int n = 0;
  if (a.ok())
    for (const auto& x : *a) n += x.outcome == Outcome::answered;
  return n;
}

// The latest time on the session clock that the database holds.
double last_time(const std::vector<AttemptRecord>& a, const std::vector<EventRecord>& e) {
  double t = 0;
  for (const auto& x : a)
    if (x.onset_s) t = std::max(t, *x.onset_s + x.second_click_s.value_or(0));
  for (const auto& x : e) t = std::max(t, x.t_s);
  return t;
}

}  // namespace

// Item 17: the X server dies mid-session. The process exits (not by a
// signal) with the session aborted, an abort event, and every answered trial saved.
TEST(GlSession, LosingTheXServerEndsTheSessionAbortedWithEverythingSaved) {
  TempDir t;
  Xvfb x;
  if (!x.start(t.dir)) GTEST_SKIP() << "no Xvfb to run an X server of the test's own";
  const std::string db = t.file("x.sqlite");
  const pid_t pid = proc::spawn(kExe, {"--participant", "X", "--db", db, "--config", short_study(t, 30),
                                       "--simulate", quick_observer(t)},
                                t.file("x.out"), t.file("x.err"), on_display(x));
  ASSERT_TRUE(proc::poll_until([&] { return answered_in(db) >= 2; }, 180)) << slurp(t.file("x.err"));
  const int before = answered_in(db);
  x.kill_now();
  const int code = proc::wait_exit(pid);
  EXPECT_LT(code, 128) << "killed by signal " << code - 128 << "\n" << slurp(t.file("x.err"));
  EXPECT_EQ(code, 3) << slurp(t.file("x.err"));
  auto d = SessionDb::open_read_only(db);
  ASSERT_TRUE(d.ok()) << d.error().to_string();
  EXPECT_EQ(d->session()->status, SessionStatus::aborted);
  EXPECT_FALSE(d->session()->ended_at.empty());
  bool abort_event = false;
  const auto events = *d->events();
  for (const auto& e : events) abort_event = abort_event || (e.kind == "abort" && e.detail == "display_lost");
  EXPECT_TRUE(abort_event);
  const int after = answered_in(db);
  EXPECT_GE(after, before);
  EXPECT_NE(slurp(t.file("x.out")).find(" aborted: " + std::to_string(after) + " of 30"), std::string::npos)
      << slurp(t.file("x.out"));
  EXPECT_NE(slurp(t.file("x.out")).find("--resume"), std::string::npos);
}

// Item 19: a windowed resume continues the session clock: every attempt and
// event after the resume is later than everything recorded before it.
TEST(GlSession, WindowedResumeContinuesTheSessionClock) {
  TempDir t;
  Xvfb x;
  if (!x.start(t.dir)) GTEST_SKIP() << "no Xvfb to run an X server of the test's own";
  const std::string db = t.file("r.sqlite");
  const std::string obs = quick_observer(t), study = short_study(t, 5);
  const pid_t pid = proc::spawn(kExe, {"--participant", "R", "--db", db, "--config", study, "--simulate", obs},
                                t.file("a.out"), t.file("a.err"), on_display(x));
  ASSERT_TRUE(proc::poll_until([&] { return answered_in(db) >= 2; }, 180)) << slurp(t.file("a.err"));
  kill(pid, SIGTERM);
  ASSERT_EQ(proc::wait_exit(pid), 3) << slurp(t.file("a.err"));
  size_t n_before = 0;
  double t_before = 0;
  {
    auto d = SessionDb::open_read_only(db);
    const auto a = *d->attempts();
    const auto e = *d->events();
    n_before = a.size();
    t_before = last_time(a, e);
  }
  const pid_t again = proc::spawn(kExe, {"--db", db, "--resume", "--simulate", obs}, t.file("b.out"),
                                  t.file("b.err"), on_display(x));
  ASSERT_EQ(proc::wait_exit(again), 0) << slurp(t.file("b.err"));
  auto d = SessionDb::open_read_only(db);
  EXPECT_EQ(d->session()->status, SessionStatus::completed);
  const auto a = *d->attempts();
  ASSERT_GT(a.size(), n_before);
  // Attempts are ordered by trial: the resumed ones are those with later trial numbers.
  for (size_t i = n_before; i < a.size(); ++i)
    EXPECT_GT(*a[i].onset_s, t_before) << "trial " << a[i].trial << " attempt " << a[i].attempt;
  bool resumed = false;
  const auto events = *d->events();
  for (const auto& e : events)
    if (e.kind == "resume_session") {
      resumed = true;
      EXPECT_GT(e.t_s, t_before);
    }
  EXPECT_TRUE(resumed);
}

// Item 14 with a display: a monitor that does not exist is a start-up
// failure that leaves nothing behind, so the corrected command is not refused.
TEST(GlSession, MissingMonitorLeavesNothingBehind) {
  TempDir t;
  Xvfb x;
  if (!x.start(t.dir)) GTEST_SKIP() << "no Xvfb to run an X server of the test's own";
  const std::string db = t.file("m.sqlite");
  const std::string obs = quick_observer(t), study = short_study(t, 2);
  const pid_t bad = proc::spawn(kExe, {"--participant", "M", "--db", db, "--config", study, "--simulate", obs,
                                       "--fullscreen", "--monitor", "5"},
                                t.file("m.out"), t.file("m.err"), on_display(x));
  EXPECT_EQ(proc::wait_exit(bad), 2);
  const std::string err = slurp(t.file("m.err"));
  EXPECT_NE(err.find("--monitor"), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  for (const char* suffix : {"", "-wal", "-shm", ".lock"}) EXPECT_FALSE(fs::exists(db + suffix)) << suffix;
  const pid_t good = proc::spawn(kExe, {"--participant", "M", "--db", db, "--config", study, "--simulate", obs},
                                 t.file("g.out"), t.file("g.err"), on_display(x));
  EXPECT_EQ(proc::wait_exit(good), 0) << slurp(t.file("g.err"));
}
