// The real plm-analyze executable: bad inputs exit 2 with one line, the
// outputs follow the contract of DESIGN.md.
#include <gtest/gtest.h>

#include <sqlite3.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <regex>

#include <nlohmann/json.hpp>

#include "cli_helpers.h"
#include "sim_study.h"

namespace pa = plm::analysis;
namespace fs = std::filesystem;
using namespace plm::analysis::testing;

namespace {

// Exactly one line on stderr, naming `file`.
void expect_one_line_error(const RunResult& r, const std::string& file, const std::string& problem) {
  EXPECT_EQ(r.code, 2) << r.err;
  ASSERT_FALSE(r.err.empty());
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find(file), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(problem), std::string::npos) << r.err;
}

std::string good_session(const TempDir& d, const std::string& name, const std::string& participant,
                         const std::string& hash = "hash-default") {
  const Eigen::MatrixXd planted = planted_two_groups(8, 3, 1);
  const auto c = simulate_choices(planted, 1, 20, 0.05, std::hash<std::string>{}(name));
  const std::string path = d.file(name);
  EXPECT_EQ(write_session(path, session_info(participant, 8, 3, hash), c, 5), "");
  return path;
}

}  // namespace

TEST(Cli, HelpAndVersion) {
  TempDir d;
  RunResult r = run_analyze(d, "--help");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("--include-incomplete"), std::string::npos);
  EXPECT_NE(r.out.find("export"), std::string::npos);
  r = run_analyze(d, "--version");
  EXPECT_EQ(r.code, 0);
  EXPECT_FALSE(r.out.empty());
  EXPECT_EQ(run_analyze(d, "export --help").code, 0);
  EXPECT_EQ(run_analyze(d, "merge --version").code, 0);
}

TEST(Cli, TextFileNamedSqlite) {
  TempDir d;
  const std::string f = d.file("notes.sqlite");
  std::ofstream(f) << "participant P01 was tired\n";
  expect_one_line_error(run_analyze(d, q(f) + " --out " + q(d.file("out"))), f, "not");
}

TEST(Cli, TruncatedDatabase) {
  TempDir d;
  const std::string f = good_session(d, "p1.sqlite", "P01");
  fs::resize_file(f, fs::file_size(f) / 2);
  const RunResult r = run_analyze(d, q(f) + " --out " + q(d.file("out")));
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find(f), std::string::npos) << r.err;
}

TEST(Cli, NewerSchemaVersion) {
  TempDir d;
  const std::string f = good_session(d, "p1.sqlite", "P01");
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(f.c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db, "PRAGMA user_version = 99", nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(db);
  expect_one_line_error(run_analyze(d, q(f) + " --out " + q(d.file("out"))), f, "newer");
}

TEST(Cli, MixedStimulusSets) {
  TempDir d;
  const std::string a = good_session(d, "a.sqlite", "P01", "hash-one");
  const std::string b = good_session(d, "b.sqlite", "P02", "hash-two");
  const RunResult r = run_analyze(d, q(a) + " " + q(b) + " --out " + q(d.file("out")));
  expect_one_line_error(r, b, "mixed stimulus sets");
  EXPECT_NE(r.err.find(a), std::string::npos);
  EXPECT_FALSE(fs::exists(d.file("out/matrix.json")));
}

TEST(Cli, NoSessions) {
  TempDir d;
  fs::create_directories(d.file("empty"));
  expect_one_line_error(run_analyze(d, q(d.file("empty")) + " --out " + q(d.file("out"))), d.file("empty"),
                        "no session databases");
  const RunResult none = run_analyze(d, "--out " + q(d.file("out")));
  EXPECT_EQ(none.code, 2);
  EXPECT_EQ(std::count(none.err.begin(), none.err.end(), '\n'), 1) << none.err;
  // Only an incomplete session: nothing to analyse by default.
  const std::string f = d.file("crashed.sqlite");
  const auto c = simulate_choices(planted_two_groups(8, 3, 1), 1, 5, 0.05, 1);
  ASSERT_EQ(write_session(f, session_info("P01", 8, 3), c, 0, plm::schema::SessionStatus::crashed), "");
  expect_one_line_error(run_analyze(d, q(f) + " --out " + q(d.file("out"))), f, "--include-incomplete");
  EXPECT_EQ(run_analyze(d, q(f) + " --include-incomplete --out " + q(d.file("out"))).code, 0);
}

TEST(Cli, SessionWithZeroAnsweredTrials) {
  TempDir d;
  const std::string f = d.file("p1.sqlite");
  ASSERT_EQ(write_session(f, session_info("P01", 8, 3), {}, 0), "");
  const std::string g = good_session(d, "p2.sqlite", "P02");
  expect_one_line_error(run_analyze(d, q(g) + " " + q(f) + " --out " + q(d.file("out"))), f, "no answered trials");
}

TEST(Cli, BadUsage) {
  TempDir d;
  const std::string g = good_session(d, "p1.sqlite", "P01");
  RunResult r = run_analyze(d, q(g));  // no --out
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  r = run_analyze(d, q(g) + " --out " + q(d.file("o")) + " --restarts 3");  // fewer than 20 restarts
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  r = run_analyze(d, "export " + q(g));  // no --csv
  EXPECT_EQ(r.code, 2);
}

TEST(Cli, OutputsFollowTheContract) {
  TempDir d;
  std::vector<std::string> files;
  for (int p = 0; p < 4; ++p) files.push_back(good_session(d, "P" + std::to_string(p) + ".sqlite", "P" + std::to_string(p)));
  const std::string out = d.file("results");
  const RunResult r = run_analyze(d, q(d.path.string()) + " " + q(files[0]) + " --out " + q(out) + " --seed 5");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("counted once"), std::string::npos) << r.err;  // files[0] twice: a warning
  for (const char* f : {"matrix.json", "difference.csv", "shown.csv", "chosen.csv", "summary.json", "report.html",
                        "heatmap.png", "membership.png", "mds.png", "rt_histogram.png"})
    EXPECT_TRUE(fs::exists(out + "/" + f)) << f;
  const auto m = nlohmann::json::parse(slurp(out + "/matrix.json"));
  for (const char* k : {"walkers", "labels", "difference", "shown", "chosen", "triangle_inequality", "pca", "kmeans", "sessions"})
    EXPECT_TRUE(m.contains(k)) << k;
  EXPECT_EQ(m["sessions"].size(), 4u);
  EXPECT_EQ(m["kmeans"]["seed"], 5);
  EXPECT_EQ(m["walkers"].size(), 8u);
  const std::string csv = slurp(out + "/difference.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "walker,W0,W1,W2,W3,W4,W5,W6,W7");
  const auto s = nlohmann::json::parse(slurp(out + "/summary.json"));
  for (const char* k : {"inputs", "exclusions", "coverage", "triangle_inequality", "pca", "kmeans", "reliability",
                        "bootstrap", "mds", "participants"})
    EXPECT_TRUE(s.contains(k)) << k;
  EXPECT_EQ(s["participants"].size(), 4u);
  const std::string html = slurp(out + "/report.html");
  EXPECT_NE(html.find("data:image/png;base64,"), std::string::npos);
  EXPECT_EQ(html.find("http://"), std::string::npos);  // self-contained: no network references
  EXPECT_EQ(html.find("https://"), std::string::npos);

  // The tidy export and merge, through the executable.
  const RunResult e = run_analyze(d, "export " + q(d.path.string()) + " --csv " + q(d.file("trials.csv")));
  ASSERT_EQ(e.code, 0) << e.err;
  const std::string t = slurp(d.file("trials.csv"));
  EXPECT_EQ(t.substr(0, t.find('\n')).rfind("session_uuid,participant,trial,attempt,outcome,top_left,top_right,"
                                            "bottom_left,bottom_right,chosen_1,chosen_2,rt_ms,first_click_ms,dropped_frames",
                                            0),
            0u);
  EXPECT_EQ(std::count(t.begin(), t.end(), '\n'), 1 + 4 * (20 + 4));  // header + answered + timeouts
  const RunResult mg = run_analyze(d, "merge " + q(d.path.string()) + " " + q(files[1]) + " --out " + q(d.file("all.db")));
  ASSERT_EQ(mg.code, 0) << mg.err;
  const RunResult again = run_analyze(d, q(d.file("all.db")) + " --out " + q(d.file("merged")) + " --seed 5");
  ASSERT_EQ(again.code, 0) << again.err;
  const auto m2 = nlohmann::json::parse(slurp(d.file("merged/matrix.json")));
  EXPECT_EQ(m2["difference"], m["difference"]);
  EXPECT_EQ(m2["kmeans"], m["kmeans"]);
  EXPECT_EQ(m2["triangle_inequality"], m["triangle_inequality"]);  // the null too: same seed, same trials
  EXPECT_EQ(m["triangle_inequality"]["null_permutations"], 200);   // the default
}

TEST(Cli, TriangleInequalityBesideItsNull) {
  TempDir d;
  for (int p = 0; p < 4; ++p) good_session(d, "P" + std::to_string(p) + ".sqlite", "P" + std::to_string(p));
  const std::string out = d.file("results");
  const RunResult r = run_analyze(d, q(d.path.string()) + " --out " + q(out) + " --seed 9 --triangle-null 60");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("random answers on the same trials"), std::string::npos) << r.out;
  const auto m = nlohmann::json::parse(slurp(out + "/matrix.json"));
  const auto& t = m["triangle_inequality"];
  // The old keys keep their meaning; the null sits beside them.
  ASSERT_TRUE(t["satisfied"].is_number_integer());
  ASSERT_TRUE(t["total"].is_number_integer());
  EXPECT_DOUBLE_EQ(t["fraction"].get<double>(), t["satisfied"].get<double>() / t["total"].get<double>());
  ASSERT_TRUE(t["null_fraction"].is_number()) << t.dump();
  ASSERT_TRUE(t["null_interval"].is_array());
  ASSERT_EQ(t["null_interval"].size(), 2u);
  const double lo = t["null_interval"][0], hi = t["null_interval"][1], nf = t["null_fraction"];
  EXPECT_LE(lo, nf);
  EXPECT_LE(nf, hi);
  EXPECT_LE(hi, 1.0);
  EXPECT_EQ(t["null_permutations"], 60);
  const double p = t["null_p"];
  EXPECT_GE(p, 1.0 / 61);  // the +1 correction: never 0
  EXPECT_LE(p, 1.0);
  // summary.json carries the same figures.
  const auto s = nlohmann::json::parse(slurp(out + "/summary.json"));
  for (const char* k : {"satisfied", "total", "fraction", "null_fraction", "null_interval", "null_permutations", "null_p"})
    EXPECT_EQ(s["triangle_inequality"][k], t[k]) << k;
  EXPECT_EQ(s["triangle_inequality"]["null_seed"], 9 + 3);
  EXPECT_EQ(s["options"]["triangle_null_permutations"], 60);
  const std::string html = slurp(out + "/report.html");
  EXPECT_NE(html.find("under random answers on the same trials"), std::string::npos);
  EXPECT_NE(html.find("60 permutations"), std::string::npos);
  // Out of range: bad usage.
  EXPECT_EQ(run_analyze(d, q(d.path.string()) + " --out " + q(d.file("o")) + " --triangle-null 0").code, 2);
}

// ---- issue 11 ----

namespace {

std::vector<std::string> names_in(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

// Adds an attempt to a closed session through the schema layer.
void append(const std::string& path, const plm::schema::AttemptRecord& a) {
  auto db = plm::schema::SessionDb::open_for_append(path);
  ASSERT_TRUE(db.ok()) << db.error().to_string();
  ASSERT_TRUE(db->append_attempt(a).ok());
}

// Trial `trial` of the session at `path`, answered a second time.
plm::schema::AttemptRecord answered_again(const std::string& path, int trial) {
  auto db = plm::schema::SessionDb::open_read_only(path);
  plm::schema::AttemptRecord again;
  int last_attempt = 0;
  const auto rows = db->attempts();
  for (const auto& a : *rows)
    if (!a.practice && a.trial == trial) {
      again = a;
      last_attempt = std::max(last_attempt, a.attempt);
    }
  again.attempt = last_attempt + 1;
  again.slot = 1000;
  return again;
}

}  // namespace

// Item 22: a mode-444 session in a mode-555 folder (a share, a read-only
// mount) is analysed, exported and merged, and nothing appears beside it.
TEST(CliIssue11, ReadOnlySessionsInReadOnlyFolder) {
  TempDir d;
  const fs::path share = d.path / "share";
  fs::create_directories(share);
  for (int p = 0; p < 3; ++p) good_session(d, "share/P" + std::to_string(p) + ".sqlite", "P" + std::to_string(p));
  const auto before = names_in(share);
  for (const auto& n : before) fs::permissions(share / n, fs::perms::owner_read | fs::perms::group_read | fs::perms::others_read);
  fs::permissions(share, fs::perms::owner_read | fs::perms::owner_exec | fs::perms::group_read |
                             fs::perms::group_exec | fs::perms::others_read | fs::perms::others_exec);
  const RunResult a = run_analyze(d, q(share.string()) + " --out " + q(d.file("out")));
  const RunResult e = run_analyze(d, "export " + q(share.string()) + " --csv " + q(d.file("t.csv")));
  const RunResult m = run_analyze(d, "merge " + q(share.string()) + " --out " + q(d.file("all.sqlite")));
  const auto after = names_in(share);
  fs::permissions(share, fs::perms::owner_all, fs::perm_options::add);
  EXPECT_EQ(a.code, 0) << a.err;
  EXPECT_EQ(e.code, 0) << e.err;
  EXPECT_EQ(m.code, 0) << m.err;
  EXPECT_EQ(after, before);  // no -shm or -wal (root ignores the mode bits: this is the check there)
}

// Item 23: a trial answered twice is refused, naming the file and the trial,
// alone and when it would win over a clean copy of the same session.
TEST(CliIssue11, TrialAnsweredTwiceIsRefused) {
  TempDir d;
  const std::string clean = good_session(d, "clean.sqlite", "P01");
  const std::string damaged = d.file("damaged.sqlite");
  fs::copy_file(clean, damaged);
  append(damaged, answered_again(damaged, 7));
  expect_one_line_error(run_analyze(d, q(damaged) + " --out " + q(d.file("o1"))), damaged, "trial 7 is answered twice");
  const RunResult both = run_analyze(d, q(clean) + " " + q(damaged) + " --out " + q(d.file("o2")));
  expect_one_line_error(both, damaged, "trial 7 is answered twice");
  EXPECT_FALSE(fs::exists(d.file("o2/matrix.json")));
  expect_one_line_error(run_analyze(d, "merge " + q(clean) + " " + q(damaged) + " --out " + q(d.file("m.sqlite"))),
                        damaged, "answered twice");
  EXPECT_FALSE(fs::exists(d.file("m.sqlite")));
  EXPECT_EQ(run_analyze(d, q(clean) + " --out " + q(d.file("o3"))).code, 0);
}

// Item 24: every numeric option out of range, not a number, or not plainly
// written is bad usage (exit 2, one line naming the option), never ignored.
TEST(CliIssue11, NumericOptionsAreValidated) {
  TempDir d;
  const std::string g = good_session(d, "p1.sqlite", "P01");
  const std::string base = q(g) + " --out " + q(d.file("o")) + " ";
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"--max-timeout-share", "30"},  {"--max-timeout-share", "nan"}, {"--max-timeout-share", "-0.1"},
      {"--max-timeout-share", "''"},  {"--max-median-rt", "-1"},      {"--max-median-rt", "0"},
      {"--max-median-rt", "inf"},     {"--max-median-rt", "2s"},      {"--seed", "''"},
      {"--seed", "-1"},               {"--seed", "0x10"},             {"--seed", "1.5"},
      {"--seed", "18446744073709551616"}, {"--restarts", "0x20"},     {"--restarts", "''"},
      {"--split-half", "0"},          {"--bootstrap", "-5"},          {"--triangle-null", "nan"}};
  for (const auto& [option, value] : bad) {
    const RunResult r = run_analyze(d, base + option + " " + value);
    EXPECT_EQ(r.code, 2) << option << " " << value << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find(option), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(d.file("o/matrix.json"))) << option << " " << value;
  }
  // In range: accepted and used (a leading zero is decimal, not octal).
  const RunResult ok = run_analyze(d, base + "--max-timeout-share 1 --max-median-rt 30 --seed 010 --triangle-null 20");
  ASSERT_EQ(ok.code, 0) << ok.err;
  EXPECT_EQ(nlohmann::json::parse(slurp(d.file("o/matrix.json")))["kmeans"]["seed"], 10);
  // A share of 0 excludes the participant with timeouts: nothing left.
  EXPECT_EQ(run_analyze(d, base + "--max-timeout-share 0").code, 2);
}

// Item 25: a mistyped command is named as one, with the closest command;
// --help shows the defaults; --version is "plm-analyze VERSION".
TEST(CliIssue11, UnknownCommandHelpAndVersion) {
  TempDir d;
  RunResult r = run_analyze(d, "exprt " + q(d.file("x.sqlite")) + " --csv " + q(d.file("x.csv")));
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "plm-analyze: unknown command 'exprt' (did you mean 'export'?)\n");
  r = run_analyze(d, "merg a.sqlite --out b.sqlite");
  EXPECT_NE(r.err.find("did you mean 'merge'?"), std::string::npos) << r.err;
  r = run_analyze(d, "analyse --out o");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("unknown command 'analyse'"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  // A folder or file of that name is a session input, not a command.
  fs::create_directories(d.file("exprt"));
  r = run_analyze(d, "exprt --out o");  // run_analyze does not cd: the relative name is not there
  EXPECT_NE(r.err.find("unknown command"), std::string::npos) << r.err;
  r = run_analyze(d, q(d.file("exprt")) + " --out " + q(d.file("o")));
  EXPECT_NE(r.err.find("no session databases"), std::string::npos) << r.err;

  r = run_analyze(d, "--help");
  EXPECT_EQ(r.code, 0);
  for (const char* s : {"--seed UINT=1", "=20", "=1000", "=200", "=off"})
    EXPECT_NE(r.out.find(s), std::string::npos) << s << "\n" << r.out;
  const std::string version = run_analyze(d, "--version").out;
  EXPECT_TRUE(std::regex_match(version, std::regex("plm-analyze [0-9]+\\.[0-9]+\\.[0-9]+[^ \n]*\n"))) << version;
  for (const char* args : {"export --version", "merge --version"}) {
    r = run_analyze(d, args);
    EXPECT_EQ(r.code, 0);
    EXPECT_EQ(r.out, version) << args;
  }
}
