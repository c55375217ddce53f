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
#include "schema/session_db.h"

extern char** environ;

namespace fs = std::filesystem;
using namespace plm::schema;

namespace {

const std::string kExe = PLM_BINARY_DIR "/experiment/plm-experiment";
const std::string kObserver = PLM_SOURCE_DIR "/experiment/observers/default21-style-observer.json";

struct TempDir {
  fs::path dir;
  TempDir() {
    dir = fs::temp_directory_path() / ("plm-exp-test-" + new_uuid());
    fs::create_directories(dir);
  }
  ~TempDir() { fs::remove_all(dir); }
  std::string file(const std::string& name) const { return (dir / name).string(); }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(file(name), std::ios::binary) << text;
    return file(name);
  }
};

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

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
  EXPECT_FALSE(s.stimulus_set_hash.empty());
  EXPECT_NE(s.observer_json.find("noise_sd"), std::string::npos);
  EXPECT_NE(s.walkers_json.find("\"M1\""), std::string::npos);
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
