// plm-experiment as a user runs it: real executable, real SQLite files,
// the built-in default21 set and the shipped simulated observers.
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <thread>

#include "experiment/experiment_app.h"
#include "experiment/session_log.h"
#include "experiment/trial_plan.h"
#include "process.h"
#include "schema/session_db.h"
#include "stimuli/procedural_walker.h"

extern char** environ;

namespace fs = std::filesystem;
using namespace plm::schema;

namespace {

const std::string kExe = PLM_BINARY_DIR "/experiment/plm-experiment";
using plm_test::slurp;
using plm_test::TempDir;
const std::string kObserver = PLM_SOURCE_DIR "/experiment/observers/default21-style-observer.json";

struct Exec {
  int code = -1;
  std::string out, err;
};

pid_t spawn(const std::vector<std::string>& args, const std::string& out, const std::string& err) {
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  std::vector<char*> argv;
  std::vector<std::string> all = {kExe};
  all.insert(all.end(), args.begin(), args.end());
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = -1;
  int rc = posix_spawn(&pid, kExe.c_str(), &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  return rc == 0 ? pid : -1;
}

int wait_exit(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

Exec run(const TempDir& t, const std::vector<std::string>& args) {
  Exec r;
  pid_t pid = spawn(args, t.file("stdout.txt"), t.file("stderr.txt"));
  EXPECT_GT(pid, 0);
  r.code = wait_exit(pid);
  r.out = slurp(t.file("stdout.txt"));
  r.err = slurp(t.file("stderr.txt"));
  return r;
}

int lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

std::string observer(const TempDir& t, double timeout_rate, long long seed) {
  return t.write("obs-observer.json", R"({"truth": {"kind": "style"}, "noise_sd": 0.2, "lapse_rate": 0.02,
    "rt_log_mean": 0.8, "rt_log_sd": 0.3, "timeout_rate": )" +
                                         std::to_string(timeout_rate) + R"(, "seed": )" + std::to_string(seed) + "}");
}

int answered(const std::vector<AttemptRecord>& a) {
  int n = 0;
  for (const auto& x : a) n += x.outcome == Outcome::answered && !x.practice;
  return n;
}

double end_time(const AttemptRecord& a, double limit) {
  return *a.onset_s + (a.outcome == Outcome::answered ? *a.second_click_s : limit);
}

}  // namespace

TEST(PlmExperiment, HeadlessSimulatedSessionGives63AnsweredAndTimeoutsAsExtraAttempts) {
  TempDir t;
  std::string obs = observer(t, 0.15, 3);
  Exec r = run(t, {"--participant", "P01", "--db", t.file("P01.sqlite"), "--headless", "--simulate", obs, "--seed", "7"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("completed: 63 of 63"), std::string::npos) << r.out;
  auto db = SessionDb::open_read_only(t.file("P01.sqlite"));
  ASSERT_TRUE(db.ok()) << db.error().to_string();
  auto s = *db->session();
  EXPECT_EQ(s.status, SessionStatus::completed);
  EXPECT_EQ(s.participant, "P01");
  EXPECT_EQ(s.seed, 7);
  EXPECT_EQ(s.mode, "headless");
  EXPECT_EQ(s.stimulus_set_name, "default21");
  // A style observer's headless session generates no frames: it records the
  // baked summary of the built-in set, which is the generated set's.
  const plm::StimulusSet generated = *plm::open_stimulus_set("default21");
  EXPECT_EQ(s.stimulus_set_hash, plm::compute_stimulus_set_hash(generated));
  EXPECT_EQ(s.walkers_json, plm::walker_metadata(generated));
  EXPECT_NE(s.observer_json.find("noise_sd"), std::string::npos);
  auto a = *db->attempts();
  EXPECT_EQ(answered(a), 63);
  int timeouts = 0;
  std::set<int> answered_trials, slots;
  for (const auto& x : a) {
    std::set<std::string> u(x.walkers.begin(), x.walkers.end());
    EXPECT_EQ(u.size(), 4u);
    EXPECT_TRUE(slots.insert(x.slot).second) << "slot shown twice";
    if (x.outcome == Outcome::timeout) {
      ++timeouts;
      EXPECT_TRUE(x.chosen_1.empty());
    } else {
      ASSERT_EQ(x.outcome, Outcome::answered);
      EXPECT_TRUE(answered_trials.insert(x.trial).second);
      EXPECT_EQ(x.input_method, "simulated");
      EXPECT_GT(*x.second_click_s, *x.first_click_s);
      EXPECT_GT(x.frames_drawn, 0);
    }
  }
  EXPECT_GT(timeouts, 2);  // 15 % timeout rate
  EXPECT_EQ(int(a.size()), 63 + timeouts);
  EXPECT_EQ(*answered_trials.rbegin(), 63);
}

TEST(PlmExperiment, SameSeedSamePlanAndSession) {
  TempDir t;
  std::string obs = observer(t, 0.05, 9);
  ASSERT_EQ(run(t, {"--participant", "A", "--db", t.file("a.sqlite"), "--headless", "--simulate", obs, "--seed", "11"}).code, 0);
  ASSERT_EQ(run(t, {"--participant", "B", "--db", t.file("b.sqlite"), "--headless", "--simulate", obs, "--seed", "11"}).code, 0);
  ASSERT_EQ(run(t, {"--participant", "C", "--db", t.file("c.sqlite"), "--headless", "--simulate", obs, "--seed", "12"}).code, 0);
  auto a = SessionDb::open_read_only(t.file("a.sqlite"));
  auto b = SessionDb::open_read_only(t.file("b.sqlite"));
  auto c = SessionDb::open_read_only(t.file("c.sqlite"));
  auto pa = *a->plan(), pb = *b->plan(), pc = *c->plan();
  ASSERT_EQ(pa.size(), 189u);
  int same_c = 0;
  for (size_t i = 0; i < pa.size(); ++i) {
    EXPECT_EQ(pa[i].walkers, pb[i].walkers);
    EXPECT_EQ(pa[i].phases, pb[i].phases);
    same_c += pa[i].walkers == pc[i].walkers;
  }
  EXPECT_LT(same_c, 10);
  EXPECT_EQ(plm::experiment::compare_attempts(*a->attempts(), *b->attempts()), "");
}

TEST(PlmExperiment, KilledSessionKeepsEveryEndedAttemptIsMarkedCrashedAndResumes) {
  TempDir t;
  std::string obs = observer(t, 0.1, 5);
  // The reference: the same session run flat out.
  ASSERT_EQ(run(t, {"--participant", "K", "--db", t.file("ref.sqlite"), "--headless", "--simulate", obs, "--seed", "21"}).code, 0);
  auto reference = *SessionDb::open_read_only(t.file("ref.sqlite"))->attempts();

  const double scale = 20;  // virtual seconds per wall second
  pid_t pid = spawn({"--participant", "K", "--db", t.file("k.sqlite"), "--headless", "--simulate", obs, "--seed", "21",
                     "--realtime", "--time-scale", "20"},
                    t.file("k.out"), t.file("k.err"));
  ASSERT_GT(pid, 0);
  // The session clock starts when the database has been created; wait for it,
  // then for a few attempts, and kill the process mid-session.
  auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (!fs::exists(t.file("k.sqlite")) && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  auto t0 = std::chrono::steady_clock::now();
  for (;;) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    auto db = SessionDb::open_read_only(t.file("k.sqlite"));
    if (db.ok()) {
      auto a = db->attempts();
      if (a.ok() && a->size() >= 5) break;
    }
    ASSERT_LT(std::chrono::steady_clock::now(), deadline) << "the session did not get going";
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(700));  // into the next trial
  kill(pid, SIGKILL);
  double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(wait_exit(pid), 128 + SIGKILL);

  {
    auto db = SessionDb::open_read_only(t.file("k.sqlite"));  // includes PRAGMA integrity_check
    ASSERT_TRUE(db.ok()) << db.error().to_string();
    EXPECT_EQ(db->session()->status, SessionStatus::running);
    auto got = *db->attempts();
    ASSERT_GE(got.size(), 5u);
    ASSERT_LT(got.size(), reference.size());
    // What it holds is exactly the start of the uninterrupted session ...
    std::vector<AttemptRecord> prefix(reference.begin(), reference.begin() + long(got.size()));
    EXPECT_EQ(plm::experiment::compare_attempts(prefix, got), "");
    // ... and nothing that ended before the kill is missing (0.3 s margin for start-up).
    for (const auto& r : reference)
      if (end_time(r, 10.0) < (wall - 0.3) * scale) {
        bool found = false;
        for (const auto& g : got) found = found || (g.trial == r.trial && g.attempt == r.attempt);
        EXPECT_TRUE(found) << "trial " << r.trial << " ended at " << end_time(r, 10) << " s, killed at "
                           << wall * scale << " s";
      }
  }

  // Starting again on that file: marked crashed, and refused without --resume.
  Exec again = run(t, {"--participant", "K", "--db", t.file("k.sqlite"), "--headless", "--simulate", obs});
  EXPECT_EQ(again.code, 2);
  EXPECT_NE(again.err.find("--resume"), std::string::npos) << again.err;
  {
    auto db = SessionDb::open_read_only(t.file("k.sqlite"));
    EXPECT_EQ(db->session()->status, SessionStatus::crashed);
    bool crashed_event = false;
    auto events = *db->events();
    for (const auto& e : events) crashed_event = crashed_event || e.kind == "crashed";
    EXPECT_TRUE(crashed_event);
  }

  Exec resumed = run(t, {"--participant", "K", "--db", t.file("k.sqlite"), "--headless", "--simulate", obs, "--resume"});
  ASSERT_EQ(resumed.code, 0) << resumed.err;
  auto db = SessionDb::open_read_only(t.file("k.sqlite"));
  EXPECT_EQ(db->session()->status, SessionStatus::completed);
  auto all = *db->attempts();
  EXPECT_EQ(answered(all), 63);
  std::set<int> trials, slots;
  for (const auto& a : all) {
    EXPECT_TRUE(slots.insert(a.slot).second) << "slot " << a.slot << " shown twice";
    if (a.outcome == Outcome::answered) {
      EXPECT_TRUE(trials.insert(a.trial).second);
    }
  }
  EXPECT_EQ(trials.size(), 63u);
  EXPECT_EQ(*trials.rbegin(), 63);
}

TEST(PlmExperiment, SigtermAbortsWithEverythingSavedAndResumeCompletes) {
  TempDir t;
  std::string obs = observer(t, 0.0, 6);
  pid_t pid = spawn({"--participant", "S", "--db", t.file("s.sqlite"), "--headless", "--simulate", obs, "--realtime",
                     "--time-scale", "20"},
                    t.file("s.out"), t.file("s.err"));
  // Signal mid-session: wait for the database (a busy machine under the
  // sanitizers may take seconds to get there), then let a few trials run.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (!fs::exists(t.file("s.sqlite")) && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  kill(pid, SIGTERM);
  EXPECT_EQ(wait_exit(pid), 3) << slurp(t.file("s.err"));
  {
    auto db = SessionDb::open_read_only(t.file("s.sqlite"));
    ASSERT_TRUE(db.ok());
    EXPECT_EQ(db->session()->status, SessionStatus::aborted);
    EXPECT_FALSE(db->session()->ended_at.empty());
    bool abort_event = false;
    auto events = *db->events();
    for (const auto& e : events) abort_event = abort_event || (e.kind == "abort" && e.detail == "signal");
    EXPECT_TRUE(abort_event);
    EXPECT_LT(answered(*db->attempts()), 63);
  }
  Exec r = run(t, {"--db", t.file("s.sqlite"), "--headless", "--simulate", obs, "--resume"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(answered(*SessionDb::open_read_only(t.file("s.sqlite"))->attempts()), 63);
}

TEST(PlmExperiment, ReplayGivesTheSameTrials) {
  TempDir t;
  std::string obs = observer(t, 0.1, 8);
  ASSERT_EQ(run(t, {"--participant", "R", "--db", t.file("orig.sqlite"), "--headless", "--simulate", obs}).code, 0);
  Exec r = run(t, {"--db", t.file("replay.sqlite"), "--headless", "--replay", t.file("orig.sqlite")});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("replay matches"), std::string::npos);
  auto a = SessionDb::open_read_only(t.file("orig.sqlite"));
  auto b = SessionDb::open_read_only(t.file("replay.sqlite"));
  EXPECT_EQ(b->session()->mode, "replay");
  EXPECT_EQ(b->session()->participant, "R");
  EXPECT_EQ(b->session()->seed, a->session()->seed);
  auto x = *a->attempts(), y = *b->attempts();
  ASSERT_EQ(x.size(), y.size());
  for (size_t i = 0; i < x.size(); ++i) {
    EXPECT_EQ(x[i].walkers, y[i].walkers);
    EXPECT_EQ(x[i].outcome, y[i].outcome);
    EXPECT_EQ(x[i].chosen_1, y[i].chosen_1);
    EXPECT_EQ(x[i].chosen_2, y[i].chosen_2);
    if (x[i].second_click_s) {
      EXPECT_NEAR(*x[i].second_click_s, *y[i].second_click_s, 1e-9);
    }
  }
}

// The replay check itself: equal lists pass; a changed choice, screen or
// click time is reported, click times within the tolerance only when asked.
TEST(PlmExperiment, CompareAttemptsNamesTheFirstDifference) {
  TempDir t;
  std::string obs = observer(t, 0.1, 8);
  ASSERT_EQ(run(t, {"--participant", "C", "--db", t.file("c.sqlite"), "--headless", "--simulate", obs}).code, 0);
  const auto a = *SessionDb::open_read_only(t.file("c.sqlite"))->attempts();
  ASSERT_GT(a.size(), 3u);
  using plm::experiment::compare_attempts;
  EXPECT_EQ(compare_attempts(a, a), "");
  auto late = a;
  size_t k = 0;
  while (!late[k].second_click_s) ++k;
  *late[k].second_click_s += 0.015;
  EXPECT_NE(compare_attempts(a, late).find("different click times"), std::string::npos);
  EXPECT_EQ(compare_attempts(a, late, plm::experiment::kWindowReplayToleranceS), "");
  *late[k].second_click_s += 0.015;  // 30 ms late: beyond the window tolerance
  EXPECT_NE(compare_attempts(a, late, plm::experiment::kWindowReplayToleranceS), "");
  auto other = a;
  std::swap(other[k].chosen_1, other[k].walkers[0] == other[k].chosen_1 ? other[k].walkers[1] : other[k].walkers[0]);
  EXPECT_NE(compare_attempts(a, other).find("different"), std::string::npos);
  auto fewer = a;
  fewer.pop_back();
  EXPECT_NE(compare_attempts(a, fewer).find("replayed"), std::string::npos);
}

TEST(PlmExperiment, WriteConfigWritesLoadableDefaultsAndRefusesToOverwrite) {
  TempDir t;
  Exec r = run(t, {"--write-config", t.file("study.json")});
  ASSERT_EQ(r.code, 0) << r.err;
  std::string first = slurp(t.file("study.json"));
  EXPECT_NE(first.find("\"time_limit_s\": 10"), std::string::npos);
  Exec again = run(t, {"--write-config", t.file("study.json")});
  EXPECT_EQ(again.code, 2);
  EXPECT_EQ(slurp(t.file("study.json")), first);
  // A config with fewer trials is honoured.
  t.write("short.json", R"({"trials": 5, "practice_trials": 2, "design": "balanced"})");
  Exec s = run(t, {"--participant", "P", "--db", t.file("p.sqlite"), "--config", t.file("short.json"), "--headless",
                  "--simulate", kObserver});
  ASSERT_EQ(s.code, 0) << s.err;
  auto db = SessionDb::open_read_only(t.file("p.sqlite"));
  auto a = *db->attempts();
  EXPECT_EQ(answered(a), 5);
  int practice = 0;
  for (const auto& x : a) practice += x.practice && x.outcome == Outcome::answered;
  EXPECT_EQ(practice, 2);
  EXPECT_EQ(db->session()->design, "balanced");
}

TEST(PlmExperiment, CompletedDatabaseIsRefusedAndForceMovesItAside) {
  TempDir t;
  t.write("short.json", R"({"trials": 3})");
  std::vector<std::string> args = {"--participant", "P", "--db", t.file("p.sqlite"), "--config", t.file("short.json"),
                                   "--headless", "--simulate", kObserver};
  ASSERT_EQ(run(t, args).code, 0);
  std::string before = slurp(t.file("p.sqlite"));
  Exec r = run(t, args);
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("completed"), std::string::npos);
  EXPECT_EQ(slurp(t.file("p.sqlite")), before);
  args.push_back("--force");
  ASSERT_EQ(run(t, args).code, 0);
  int backups = 0;
  for (const auto& e : fs::directory_iterator(t.dir))
    if (e.path().filename().string().rfind("p.sqlite.bak-", 0) == 0) {
      ++backups;
      EXPECT_EQ(slurp(e.path().string()), before);
    }
  EXPECT_EQ(backups, 1);
}

TEST(PlmExperiment, BadInputsExitTwoWithOneLineAndTouchNothing) {
  TempDir t;
  std::string db = t.file("x.sqlite");
  struct Case {
    std::string name;
    std::vector<std::string> args;
    std::string expect;  // in the one stderr line
  };
  std::string broken = t.write("broken.json", "{\"trials\": 63,\n \"time_limit_s\": }");
  std::string wrong = t.write("wrong.json", R"({"time_limit_s": "ten"})");
  std::string unknown = t.write("unknown.json", R"({"trails": 63})");
  std::string obs_wrong = t.write("bad-observer.json", R"({"truth": {"kind": "style"}, "noise_sd": "high"})");
  std::string obs_kind = t.write("kind-observer.json", R"({"truth": {"kind": "oracle"}})");
  std::string obs_matrix = t.write("m-observer.json", R"({"truth": {"kind": "matrix", "path": "missing.json"}})");
  std::string not_set = t.write("set.json", R"({"format": "something else"})");
  std::string text_set = t.write("walkers.txt", "M1 M2 M3\n");
  std::string file = t.write("a-file", "x");
  std::vector<Case> cases = {
      {"broken config", {"--config", broken}, "broken.json:line 2"},
      {"wrong type", {"--config", wrong}, "wrong.json:key time_limit_s: expected a number"},
      {"unknown key", {"--config", unknown}, "unknown.json:key trails: unknown key"},
      {"observer type", {"--simulate", obs_wrong}, "bad-observer.json:key noise_sd: expected a number"},
      {"observer kind", {"--simulate", obs_kind}, "kind-observer.json:key truth.kind"},
      {"observer matrix", {"--simulate", obs_matrix}, "missing.json"},
      {"not a set", {"--stimuli", not_set}, "set.json"},
      {"text set", {"--stimuli", text_set}, "walkers.txt"},
  };
  for (const auto& c : cases) {
    std::vector<std::string> args = {"--participant", "P", "--db", db, "--headless"};
    if (std::find(c.args.begin(), c.args.end(), "--simulate") == c.args.end()) {
      args.push_back("--simulate");
      args.push_back(kObserver);
    }
    args.insert(args.end(), c.args.begin(), c.args.end());
    Exec r = run(t, args);
    EXPECT_EQ(r.code, 2) << c.name << ": " << r.err;
    EXPECT_EQ(lines(r.err), 1) << c.name << ": " << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << c.name << ": " << r.err;
    EXPECT_EQ(r.err.find("terminate"), std::string::npos) << c.name;
    EXPECT_FALSE(fs::exists(db)) << c.name << " left a database behind";
    fs::remove(db);
  }

  // An unwritable database path (a folder that is a file).
  Exec u = run(t, {"--participant", "P", "--db", file + "/x.sqlite", "--headless", "--simulate", kObserver});
  EXPECT_EQ(u.code, 2) << u.err;
  EXPECT_EQ(lines(u.err), 1) << u.err;
  EXPECT_NE(u.err.find("a-file/x.sqlite"), std::string::npos) << u.err;

  // A corrupt database: refused, byte for byte untouched, also with --resume.
  std::string corrupt = t.write("corrupt.sqlite", "SQLite format 3 but not really, just text\n");
  for (std::vector<std::string> extra : {std::vector<std::string>{}, {"--resume"}}) {
    std::vector<std::string> args = {"--participant", "P", "--db", corrupt, "--headless", "--simulate", kObserver};
    args.insert(args.end(), extra.begin(), extra.end());
    Exec c = run(t, args);
    EXPECT_EQ(c.code, 2) << c.err;
    EXPECT_EQ(lines(c.err), 1) << c.err;
    EXPECT_NE(c.err.find("corrupt.sqlite"), std::string::npos) << c.err;
    EXPECT_EQ(slurp(corrupt), "SQLite format 3 but not really, just text\n");
  }
  // A replay source that is not a session database.
  Exec rp = run(t, {"--db", db, "--headless", "--replay", text_set});
  EXPECT_EQ(rp.code, 2) << rp.err;
  EXPECT_EQ(lines(rp.err), 1) << rp.err;
  EXPECT_FALSE(fs::exists(db));
}

TEST(PlmExperiment, WindowModuleLoadsOnlyForAWindowAndABrokenOneIsOneLine) {
  // The window front end is a module loaded when a window is asked for
  // (experiment/window_module.h): a headless session never touches it, and a
  // module that does not load is one line and exit 2, with no database left.
  if (!fs::exists(PLM_BINARY_DIR "/experiment/plm-experiment-window.so"))
    GTEST_SKIP() << "this build has no window front end (PLM_BUILD_GUI off)";
  TempDir t;
  const std::string broken = t.write("plm-experiment-window.so", "not a shared library\n");
  setenv("PLM_WINDOW_MODULE", broken.c_str(), 1);
  const Exec headless = run(t, {"--participant", "P", "--db", t.file("h.sqlite"), "--headless", "--simulate",
                                kObserver, "--seed", "3"});
  const Exec windowed = run(t, {"--participant", "P", "--db", t.file("w.sqlite"), "--simulate", kObserver});
  unsetenv("PLM_WINDOW_MODULE");
  EXPECT_EQ(headless.code, 0) << headless.err;
  EXPECT_EQ(windowed.code, 2) << windowed.err;
  EXPECT_EQ(lines(windowed.err), 1) << windowed.err;
  EXPECT_NE(windowed.err.find(broken + ": the window front end does not load ("), std::string::npos) << windowed.err;
  EXPECT_FALSE(fs::exists(t.file("w.sqlite")));
}

TEST(PlmExperiment, HelpAndVersion) {
  TempDir t;
  Exec v = run(t, {"--version"});
  EXPECT_EQ(v.code, 0);
  EXPECT_FALSE(v.out.empty());
  Exec h = run(t, {"--help"});
  EXPECT_EQ(h.code, 0);
  EXPECT_NE(h.out.find("--simulate"), std::string::npos);
  Exec n = run(t, {"--participant", "P"});
  EXPECT_EQ(n.code, 2);
  EXPECT_EQ(lines(n.err), 1);
}

// Seeds are decimal: a zero-padded "08" is seed 8 (CLI11 alone reads it as
// octal and fails), and "12x" is refused with one line.
TEST(PlmExperiment, SeedIsDecimalEvenWithLeadingZeros) {
  TempDir t;
  const std::string obs = std::string(PLM_SOURCE_DIR) + "/experiment/observers/default21-style-observer.json";
  ASSERT_EQ(run(t, {"--participant", "A", "--db", t.file("a.sqlite"), "--headless", "--simulate", obs, "--seed", "08"}).code, 0);
  ASSERT_EQ(run(t, {"--participant", "B", "--db", t.file("b.sqlite"), "--headless", "--simulate", obs, "--seed", "8"}).code, 0);
  auto a = plm::schema::SessionDb::open_read_only(t.file("a.sqlite"));
  auto b = plm::schema::SessionDb::open_read_only(t.file("b.sqlite"));
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->session()->seed, 8);
  EXPECT_EQ(b->session()->seed, 8);
  Exec bad = run(t, {"--participant", "C", "--db", t.file("c.sqlite"), "--headless", "--simulate", obs, "--seed", "12x"});
  EXPECT_EQ(bad.code, 2);
  EXPECT_EQ(lines(bad.err), 1);
  EXPECT_NE(bad.err.find("--seed"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(t.file("c.sqlite")));
}

// ---- hardening: sessions (start-up failures, one writer, responders, WAL, full disk) ----

namespace {

Exec run_with(const TempDir& t, const std::vector<std::string>& args, const proc::Options& o) {
  Exec r;
  pid_t pid = proc::spawn(kExe, args, t.file("stdout.txt"), t.file("stderr.txt"), o);
  EXPECT_GT(pid, 0);
  r.code = proc::wait_exit(pid);
  r.out = slurp(t.file("stdout.txt"));
  r.err = slurp(t.file("stderr.txt"));
  return r;
}

std::vector<std::string> files_in(const TempDir& t) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(t.dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

bool has_event(const std::string& db, const std::string& kind) {
  auto d = SessionDb::open_read_only(db);
  if (!d.ok()) return false;
  const auto events = d->events();
  if (!events.ok()) return false;
  for (const auto& e : *events)
    if (e.kind == kind) return true;
  return false;
}

size_t attempts_in(const std::string& db) {
  auto d = SessionDb::open_read_only(db);
  if (!d.ok()) return 0;
  auto a = d->attempts();
  return a.ok() ? a->size() : 0;
}

// A person's session as the window records it (mode window, no observer):
// `n` trials answered by mouse through the scheduler, then quit (aborted).
void person_session(const std::string& path, int n) {
  using namespace plm::experiment;
  StudyConfig c;
  c.seed = 4;
  const plm::StimulusSet set = *plm::open_stimulus_set("default21");
  const auto plan = *make_study_plan(c, set.ids(), 4);
  SessionInfo info;
  info.uuid = new_uuid();
  info.participant = "P";
  info.seed = 4;
  info.design = c.design;
  info.config_json = to_json(c).dump();
  info.mode = "window";
  info.software_version = "test";
  info.stimulus_set_name = set.name;
  info.stimulus_set_hash = set.hash;
  info.walkers_json = plm::walker_metadata(set);
  auto db = SessionDb::create(path, info, plan);
  ASSERT_TRUE(db.ok()) << db.error().to_string();
  SessionLog log(*db, "person");
  TrialScheduler s(c, plan, log);
  double t = 0;
  s.start(t);
  s.proceed(t += 2);
  while (s.answered() < n) {
    s.update(t += 1.0);  // fixation over
    ASSERT_EQ(s.screen().kind, ScreenKind::trial);
    s.frame_presented(t, 1 / 60.0);
    s.select(0, t + 0.6, InputMethod::mouse);
    s.select(1, t += 1.1, InputMethod::mouse);
  }
  s.abort(t += 0.5, "quit");
  ASSERT_TRUE(db->set_status(SessionStatus::aborted, utc_now_iso8601()).ok());
}

}  // namespace

// Item 14: a session that cannot start (no display) creates nothing, and the
// corrected rerun is not refused.
TEST(PlmExperimentSessions, StartupFailureLeavesNoDatabaseAndTheRerunIsNotRefused) {
  TempDir t;
  const std::string db = t.file("p.sqlite");
  proc::Options no_display;
  no_display.unset_env = {"DISPLAY", "WAYLAND_DISPLAY"};
  Exec r = run_with(t, {"--participant", "P", "--db", db, "--simulate", kObserver}, no_display);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(lines(r.err), 1) << r.err;
  // "display: cannot initialise GLFW ..." (or, built without the GUI, "no window front end").
  EXPECT_TRUE(r.err.find("display") != std::string::npos || r.err.find("window") != std::string::npos) << r.err;
  EXPECT_EQ(files_in(t), (std::vector<std::string>{"stderr.txt", "stdout.txt"})) << "a file was left behind";
  Exec again = run(t, {"--participant", "P", "--db", db, "--headless", "--simulate", kObserver});
  EXPECT_EQ(again.code, 0) << again.err;
  EXPECT_EQ(SessionDb::open_read_only(db)->session()->status, SessionStatus::completed);
}

// Item 14: a resume that cannot open its window leaves the session as it was.
TEST(PlmExperimentSessions, ResumeThatCannotStartKeepsTheSessionAsItWas) {
  TempDir t;
  const std::string db = t.file("p.sqlite");
  person_session(db, 2);
  const auto before = *SessionDb::open_read_only(db)->session();
  const size_t events = SessionDb::open_read_only(db)->events()->size();
  proc::Options no_display;
  no_display.unset_env = {"DISPLAY", "WAYLAND_DISPLAY"};
  Exec r = run_with(t, {"--db", db, "--resume"}, no_display);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(lines(r.err), 1) << r.err;
  auto after = SessionDb::open_read_only(db);
  EXPECT_EQ(after->session()->status, SessionStatus::aborted);
  EXPECT_EQ(after->session()->ended_at, before.ended_at);
  EXPECT_EQ(after->events()->size(), events);
  EXPECT_EQ(after->attempts()->size(), 2u);
  EXPECT_FALSE(fs::exists(db + ".lock"));
}

// Item 14: a database whose session never showed a screen (killed while the
// window opened) does not block; it is moved aside, not deleted.
TEST(PlmExperimentSessions, NeverStartedSessionDoesNotBlockANewOne) {
  TempDir t;
  const std::string db = t.file("p.sqlite");
  {
    SessionInfo info;
    info.uuid = new_uuid();
    info.participant = "P";
    info.design = "random";
    info.config_json = "{}";
    info.mode = "window";
    info.software_version = "test";
    info.stimulus_set_name = "default21";
    info.stimulus_set_hash = "x";
    ASSERT_TRUE(SessionDb::create(db, info, {}).ok());
  }
  Exec r = run(t, {"--participant", "P", "--db", db, "--headless", "--simulate", kObserver});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("never started"), std::string::npos) << r.err;
  EXPECT_EQ(SessionDb::open_read_only(db)->session()->status, SessionStatus::completed);
  int backups = 0;
  for (const auto& name : files_in(t)) backups += name.rfind("p.sqlite.bak-", 0) == 0;
  EXPECT_EQ(backups, 1);
}

// Item 15: a second process on a live session's database is refused with a
// line naming the running one; the live session is not marked crashed, and
// after it ends, --resume continues it without a collision.
TEST(PlmExperimentSessions, SecondWriterIsRefusedNamingTheRunningOne) {
  TempDir t;
  const std::string db = t.file("s.sqlite");
  std::string obs = observer(t, 0.0, 6);
  const pid_t first = proc::spawn(kExe, {"--participant", "S", "--db", db, "--headless", "--simulate", obs,
                                         "--realtime", "--time-scale", "5"},
                                  t.file("first.out"), t.file("first.err"));
  ASSERT_GT(first, 0);
  ASSERT_TRUE(proc::poll_until([&] { return attempts_in(db) >= 1; }, 120)) << slurp(t.file("first.err"));
  for (std::vector<std::string> extra : {std::vector<std::string>{}, {"--resume"}, {"--force"}}) {
    std::vector<std::string> args = {"--participant", "S", "--db", db, "--headless", "--simulate", obs};
    args.insert(args.end(), extra.begin(), extra.end());
    Exec second = run(t, args);
    EXPECT_EQ(second.code, 2) << second.err;
    EXPECT_EQ(lines(second.err), 1) << second.err;
    EXPECT_NE(second.err.find("in use by another plm-experiment (pid " + std::to_string(first)), std::string::npos)
        << second.err;
  }
  EXPECT_EQ(SessionDb::open_read_only(db)->session()->status, SessionStatus::running);
  EXPECT_FALSE(has_event(db, "crashed"));
  kill(first, SIGTERM);
  EXPECT_EQ(proc::wait_exit(first), 3) << slurp(t.file("first.err"));
  Exec resumed = run(t, {"--db", db, "--headless", "--simulate", obs, "--resume"});
  EXPECT_EQ(resumed.code, 0) << resumed.err;
  EXPECT_EQ(answered(*SessionDb::open_read_only(db)->attempts()), 63);
  EXPECT_FALSE(fs::exists(db + ".lock"));
}

// Item 16: a person's session resumed with --simulate is refused (nothing
// changes); with --mix-responders it goes on, and every attempt says who answered.
TEST(PlmExperimentSessions, ResumeWithAnotherResponderIsRefusedUnlessAskedFor) {
  TempDir t;
  const std::string db = t.file("p.sqlite");
  person_session(db, 2);
  const std::string before = slurp(db);
  Exec r = run(t, {"--db", db, "--headless", "--simulate", kObserver, "--resume"});
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("answered by a person"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--mix-responders"), std::string::npos) << r.err;
  EXPECT_EQ(SessionDb::open_read_only(db)->session()->status, SessionStatus::aborted);
  EXPECT_EQ(attempts_in(db), 2u);
  EXPECT_EQ(slurp(db), before);

  Exec mixed = run(t, {"--db", db, "--headless", "--simulate", kObserver, "--resume", "--mix-responders"});
  ASSERT_EQ(mixed.code, 0) << mixed.err;
  auto d = SessionDb::open_read_only(db);
  EXPECT_EQ(d->session()->responders, (std::vector<std::string>{"person", "simulated"}));
  const auto all = *d->attempts();
  EXPECT_EQ(answered(all), 63);
  for (const auto& a : all) EXPECT_EQ(a.responder, a.trial <= 2 ? "person" : "simulated") << a.trial;
  EXPECT_TRUE(has_event(db, "mixed_responders"));
}

// Item 18: a killed session's file alone (what a lab copies, without the
// -wal) holds every attempt committed before the kill.
TEST(PlmExperimentSessions, KilledSessionFileAloneHoldsItsCommittedAttempts) {
  TempDir t;
  const std::string db = t.file("k.sqlite");
  const pid_t pid = proc::spawn(kExe, {"--participant", "K", "--db", db, "--headless", "--simulate",
                                       observer(t, 0.1, 5), "--realtime", "--time-scale", "20"},
                                t.file("k.out"), t.file("k.err"));
  ASSERT_TRUE(proc::poll_until([&] { return attempts_in(db) >= 5; }, 120)) << slurp(t.file("k.err"));
  // The poll is a reader, and a reader's snapshot can hold back the writer's
  // checkpoint of the attempt committed meanwhile; the next attempts'
  // checkpoints, with no reader about, copy everything (a lab copies a file at rest).
  std::this_thread::sleep_for(std::chrono::milliseconds(600));
  kill(pid, SIGKILL);
  EXPECT_EQ(proc::wait_exit(pid), 128 + SIGKILL);
  ASSERT_TRUE(fs::exists(db + "-wal"));
  const size_t with_wal = attempts_in(db);
  fs::create_directories(t.dir / "copy");
  const std::string copy = (t.dir / "copy" / "k.sqlite").string();
  fs::copy_file(db, copy);
  auto c = SessionDb::open_read_only(copy);
  ASSERT_TRUE(c.ok()) << c.error().to_string();
  EXPECT_EQ(c->attempts()->size(), with_wal);
  EXPECT_EQ(c->session()->status, SessionStatus::running);
}

// Item 20: a session whose plan ran out says it cannot be continued (no
// --resume hint), and --resume on it is refused with the reason.
TEST(PlmExperimentSessions, PlanExhaustedSessionSaysItCannotBeContinued) {
  TempDir t;
  t.write("short.json", R"({"trials": 2})");
  // Every response time is about e^10 s, beyond the limit: nobody ever answers.
  const std::string never = t.write("never-observer.json", R"({"truth": {"kind": "style"}, "rt_log_mean": 10,
    "rt_log_sd": 0.1, "timeout_rate": 0, "seed": 1})");
  const std::string db = t.file("x.sqlite");
  Exec r = run(t, {"--participant", "X", "--db", db, "--config", t.file("short.json"), "--headless", "--simulate", never});
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.out.find("aborted: 0 of 2"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("cannot be continued"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("--resume"), std::string::npos) << r.out;
  EXPECT_TRUE(has_event(db, "plan_exhausted"));
  const std::string before = slurp(db);
  for (std::vector<std::string> extra : {std::vector<std::string>{}, {"--resume"}}) {
    std::vector<std::string> args = {"--participant", "X", "--db", db, "--headless", "--simulate", never};
    args.insert(args.end(), extra.begin(), extra.end());
    Exec again = run(t, args);
    EXPECT_EQ(again.code, 2) << again.err;
    EXPECT_EQ(lines(again.err), 1) << again.err;
    EXPECT_NE(again.err.find("plan"), std::string::npos) << again.err;
    EXPECT_EQ(again.err.find("use --resume"), std::string::npos) << again.err;
  }
  EXPECT_EQ(slurp(db), before);
}

// Item 20: the disk fills up mid-session (a file-size limit makes every write
// beyond it fail, as ENOSPC would): what stdout says, the hint and the status
// in the database agree, and after the "disk" is freed --resume completes it.
TEST(PlmExperimentSessions, FullDiskStateMessageAndHintAgree) {
  TempDir t;
  const std::string obs = observer(t, 0.1, 2);
  ASSERT_EQ(run(t, {"--participant", "F", "--db", t.file("ref.sqlite"), "--headless", "--simulate", obs, "--seed", "3"}).code, 0);
  const auto full_size = static_cast<long long>(fs::file_size(t.file("ref.sqlite")));
  proc::Options limit;
  // Room for the start, not for the whole session. 8 pages: with 5, a study
  // configuration of a few KB (demographic fields, texts) left the WAL room
  // for all 63 attempts and only the final status write failed.
  limit.file_size_limit = full_size - 8 * 4096;
  const std::string db = t.file("f.sqlite");
  Exec r = run_with(t, {"--participant", "F", "--db", db, "--headless", "--simulate", obs, "--seed", "3"}, limit);
  EXPECT_EQ(r.code, 1) << r.out << r.err;
  auto d = SessionDb::open_read_only(db);
  ASSERT_TRUE(d.ok()) << d.error().to_string();
  const SessionStatus status = d->session()->status;
  const size_t kept = d->attempts()->size();
  EXPECT_GT(kept, 0u);
  EXPECT_LT(answered(*d->attempts()), 63);
  if (status == SessionStatus::running) {
    EXPECT_NE(r.out.find("still says running"), std::string::npos) << r.out;
    EXPECT_EQ(r.out.find(" aborted:"), std::string::npos) << r.out;
  } else {
    EXPECT_EQ(status, SessionStatus::aborted);
    EXPECT_NE(r.out.find(" aborted:"), std::string::npos) << r.out;
  }
  EXPECT_NE(r.out.find("--resume"), std::string::npos) << r.out;
  Exec resumed = run(t, {"--db", db, "--headless", "--simulate", obs, "--resume"});
  ASSERT_EQ(resumed.code, 0) << resumed.err;
  EXPECT_EQ(answered(*SessionDb::open_read_only(db)->attempts()), 63);
}

// Item 25: "--version" names the tool; --seed takes the forms plm-analyze
// takes (plain decimal, leading zeros; no sign, hex or junk); a mistyped
// option names the closest one; --help shows the defaults.
TEST(PlmExperimentSessions, VersionSeedFormsSuggestionsAndHelpDefaults) {
  TempDir t;
  Exec v = run(t, {"--version"});
  EXPECT_EQ(v.code, 0);
  EXPECT_EQ(v.out.rfind("plm-experiment ", 0), 0u) << v.out;
  EXPECT_EQ(lines(v.out), 1) << v.out;
  for (const std::string bad : {"-1", "0x10", "1e3", " 7", "9223372036854775808"}) {
    Exec r = run(t, {"--participant", "P", "--db", t.file("s.sqlite"), "--headless", "--simulate", kObserver,
                     "--seed", bad});
    EXPECT_EQ(r.code, 2) << bad;
    EXPECT_EQ(lines(r.err), 1) << r.err;
    EXPECT_NE(r.err.find("--seed: '" + bad + "' is not a whole number"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(t.file("s.sqlite"))) << bad;
  }
  ASSERT_EQ(run(t, {"--participant", "P", "--db", t.file("s.sqlite"), "--headless", "--simulate", kObserver,
                    "--seed", "007"}).code, 0);
  EXPECT_EQ(SessionDb::open_read_only(t.file("s.sqlite"))->session()->seed, 7);
  Exec typo = run(t, {"--participant", "P", "--db", t.file("x.sqlite"), "--headles", "--simulate", kObserver});
  EXPECT_EQ(typo.code, 2);
  EXPECT_EQ(lines(typo.err), 1) << typo.err;
  EXPECT_NE(typo.err.find("unknown option '--headles' (did you mean '--headless'?)"), std::string::npos) << typo.err;
  Exec h = run(t, {"--help"});
  EXPECT_EQ(h.code, 0);
  EXPECT_NE(h.out.find("--stimuli TEXT=default21"), std::string::npos) << h.out;
  EXPECT_NE(h.out.find("=0"), std::string::npos) << h.out;
  EXPECT_NE(h.out.find("--mix-responders"), std::string::npos) << h.out;
}
