// The real plm-analyze executable: bad inputs exit 2 with one line, the
// outputs follow the contract of docs/plm-analyze.md.
#include <gtest/gtest.h>

#include <sqlite3.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>

#include <nlohmann/json.hpp>

#include "cli_helpers.h"
#include "plot/svg_check.h"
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

// Item 16: a session whose attempts were answered by more than one responder
// (a person's session resumed with --simulate) is left out by default and
// reported with the other exclusions; --include-mixed counts it.
TEST(CliSessions, SessionWithMixedRespondersIsExcludedAndReported) {
  TempDir d;
  const std::string a = good_session(d, "p1.sqlite", "P01"), b = good_session(d, "p2.sqlite", "P02");
  const std::string mixed = good_session(d, "p3.sqlite", "P03");
  {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(mixed.c_str(), &db), SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(db, "UPDATE attempt SET responder = CASE WHEN trial <= 5 THEN 'person' ELSE 'simulated' END",
                           nullptr, nullptr, nullptr),
              SQLITE_OK);
    sqlite3_close(db);
  }
  const std::string inputs = q(a) + " " + q(b) + " " + q(mixed);
  RunResult r = run_analyze(d, inputs + " --out " + q(d.file("out")));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("2 participants"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("(1 sessions excluded)"), std::string::npos) << r.out;
  const auto summary = nlohmann::json::parse(slurp(d.file("out/summary.json")));
  ASSERT_EQ(summary["exclusions"].size(), 1u) << summary["exclusions"].dump();
  EXPECT_EQ(summary["exclusions"][0]["participant"], "P03");
  EXPECT_NE(summary["exclusions"][0]["reason"].get<std::string>().find("person, simulated"), std::string::npos);
  EXPECT_NE(summary["exclusions"][0]["reason"].get<std::string>().find("--include-mixed"), std::string::npos);

  RunResult all = run_analyze(d, inputs + " --include-mixed --out " + q(d.file("out-all")));
  ASSERT_EQ(all.code, 0) << all.err;
  EXPECT_NE(all.out.find("3 participants"), std::string::npos) << all.out;
  EXPECT_NE(all.out.find("(0 sessions excluded)"), std::string::npos) << all.out;
  EXPECT_NE(run_analyze(d, "--help").out.find("--include-mixed"), std::string::npos);
}

// Item 16: a session answered only by a simulated observer (a pilot or CI run
// left among a lab's files) does not count as a participant unless asked for.
TEST(CliSessions, SimulatedSessionIsExcludedUnlessAskedFor) {
  TempDir d;
  const std::string a = good_session(d, "p1.sqlite", "P01"), b = good_session(d, "p2.sqlite", "P02");
  const std::string pilot = good_session(d, "p3.sqlite", "PILOT");
  {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(pilot.c_str(), &db), SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(db, "UPDATE attempt SET responder = 'simulated'", nullptr, nullptr, nullptr), SQLITE_OK);
    sqlite3_close(db);
  }
  const std::string inputs = q(a) + " " + q(b) + " " + q(pilot);
  RunResult r = run_analyze(d, inputs + " --out " + q(d.file("out")));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("2 participants"), std::string::npos) << r.out;
  const auto summary = nlohmann::json::parse(slurp(d.file("out/summary.json")));
  ASSERT_EQ(summary["exclusions"].size(), 1u) << summary["exclusions"].dump();
  EXPECT_EQ(summary["exclusions"][0]["participant"], "PILOT");
  EXPECT_NE(summary["exclusions"][0]["reason"].get<std::string>().find("--include-simulated"), std::string::npos);
  RunResult all = run_analyze(d, inputs + " --include-simulated --out " + q(d.file("out-all")));
  ASSERT_EQ(all.code, 0) << all.err;
  EXPECT_NE(all.out.find("3 participants"), std::string::npos) << all.out;
}

// Figures for a paper: every figure as SVG (valid XML whose axis titles are
// real text), PDF and PNG; the heat map's PDF page, rasterised by pdftoppm,
// holds the matrix's colours.
TEST(CliFigures, EveryFigureIsSvgPdfAndPngWithAxisLabels) {
  TempDir d;
  std::vector<std::string> files;
  for (int p = 0; p < 4; ++p) files.push_back(good_session(d, "P" + std::to_string(p) + ".sqlite", "P" + std::to_string(p)));
  const std::string out = d.file("results");
  ASSERT_EQ(run_analyze(d, q(d.path.string()) + " --out " + q(out)).code, 0);
  const std::map<std::string, std::vector<std::string>> labels = {
      {"heatmap", {"walker (first-component order)", "D = 1 - chosen/shown (dark = similar)", "W0"}},
      {"membership", {"walker (first-component order)", "membership (share)"}},
      {"mds", {"MDS dimension 1 (D)", "MDS dimension 2 (D)"}},
      {"rt_histogram", {"response time (s)", "count (trials)"}},
      {"coverage", {"times a pair was shown (trials)", "pairs"}}};
  for (const auto& [stem, want] : labels) {
    for (const char* ext : {".svg", ".pdf", ".png"}) EXPECT_TRUE(fs::exists(out + "/" + stem + ext)) << stem << ext;
    const auto texts = plm::testing::svg_texts(out + "/" + stem + ".svg");
    ASSERT_TRUE(texts.has_value()) << stem << ".svg is not a well-formed SVG";
    for (const auto& w : want) EXPECT_TRUE(plm::testing::contains(*texts, w)) << stem << ": " << w;
  }
  const std::string html = slurp(out + "/report.html");
  for (const char* caption : {"Figure 1.", "Figure 5.", "heatmap.svg", "id=\"methods\""})
    EXPECT_NE(html.find(caption), std::string::npos) << caption;

  if (std::string(PLM_PDFTOPPM).find("NOTFOUND") != std::string::npos) GTEST_SKIP() << "pdftoppm not installed";
  const std::string page = d.file("heatmap-page");
  ASSERT_EQ(std::system(("'" + std::string(PLM_PDFTOPPM) + "' -png -r 100 -singlefile '" + out + "/heatmap.pdf' '" + page + "'").c_str()), 0);
  const std::string png = slurp(page + ".png");
  EXPECT_EQ(png.substr(1, 3), "PNG");
  EXPECT_GT(png.size(), 5000u);  // a drawn page, not a blank one
}

// Provenance: summary.json, matrix.json and the report say which build, which
// command line, when, where and from which inputs (with SHA-256) they come.
TEST(CliFigures, OutputsRecordProvenance) {
  TempDir d;
  const std::string a = good_session(d, "p1.sqlite", "P01"), b = good_session(d, "p2.sqlite", "P02");
  const std::string out = d.file("out");
  ASSERT_EQ(run_analyze(d, q(a) + " " + q(b) + " --seed 9 --out " + q(out)).code, 0);
  // The revision the build was configured from (read-only git; "unknown" outside a checkout).
  std::string rev = "unknown";
  if (FILE* p = popen(("git -C '" + std::string(PLM_SOURCE_DIR) + "' rev-parse --short=12 HEAD 2>/dev/null").c_str(), "r")) {
    char buf[64] = {};
    if (std::fgets(buf, sizeof buf, p)) rev = std::string(buf).substr(0, 12);
    if (pclose(p) != 0) rev = "unknown";
  }
  for (const char* f : {"summary.json", "matrix.json"}) {
    const auto prov = nlohmann::json::parse(slurp(out + "/" + f))["provenance"];
    ASSERT_TRUE(prov.is_object()) << f;
    EXPECT_EQ(prov["tool"], "plm-analyze");
    EXPECT_EQ(prov["git_revision"].get<std::string>().substr(0, rev.size()), rev) << f;
    const std::string cmd = prov["command_line"];
    EXPECT_NE(cmd.find("plm-analyze"), std::string::npos) << cmd;
    EXPECT_NE(cmd.find("--seed 9 --out " + out), std::string::npos) << cmd;
    EXPECT_EQ(prov["time_utc"].get<std::string>().back(), 'Z');
    EXPECT_FALSE(prov["host"].get<std::string>().empty());
    ASSERT_EQ(prov["inputs"].size(), 2u);
    EXPECT_EQ(prov["inputs"][0]["path"], a);
    EXPECT_EQ(prov["inputs"][0]["sha256"].get<std::string>().size(), 64u);
    EXPECT_EQ(prov["seeds"]["bootstrap"], 11);
  }
  const auto summary = nlohmann::json::parse(slurp(out + "/summary.json"));
  EXPECT_NE(summary["methods"].get<std::string>().find("2 participants"), std::string::npos) << summary["methods"];
  const std::string html = slurp(out + "/report.html");
  EXPECT_NE(html.find("id=\"provenance\""), std::string::npos);
  EXPECT_NE(html.find("class=\"git-revision\">" + rev), std::string::npos);
}

// docs/figures.md's pandas and R snippets, run as they are printed, on a real
// study: plm-analyze's outputs, its tidy export and plm-fit's table.
TEST(CliFigures, DocsSnippetsLoadEveryOutput) {
  const std::string fit_exe = std::string(PLM_BINARY_DIR) + "/metric/plm-fit";
  if (!fs::exists(fit_exe)) GTEST_SKIP() << "plm-fit not built";
  TempDir d;
  const Eigen::MatrixXd planted = planted_two_groups(21, 14, 4);
  fs::create_directories(d.file("sessions"));
  for (int p = 0; p < 6; ++p) {
    auto info = session_info("P" + std::to_string(p + 1), 21, 14);
    info.walkers_json = paper_walkers_json();
    ASSERT_EQ(write_session(d.file("sessions/P" + std::to_string(p + 1) + ".sqlite"), info,
                            simulate_choices(planted, 1, 63, 0.08, 50 + p), 8, plm::schema::SessionStatus::completed,
                            paper_walker_ids()),
              "");
  }
  ASSERT_EQ(run_analyze(d, q(d.file("sessions")) + " --out " + q(d.file("results"))).code, 0);
  ASSERT_EQ(run_analyze(d, "export " + q(d.file("sessions")) + " --csv " + q(d.file("trials.csv"))).code, 0);
  ASSERT_EQ(std::system(("cd " + q(d.path.string()) + " && '" + fit_exe +
                         "' --matrix results/matrix.json --out fit --cells angles-manhattan,positions-squared --starts 5 "
                         "--samples 16 --bootstrap 5 --no-cv >fit.log 2>&1").c_str()),
            0)
      << slurp(d.file("fit.log"));
  // The fenced blocks of the page, exactly as a reader copies them.
  const std::string doc = slurp(std::string(PLM_SOURCE_DIR) + "/docs/figures.md");
  auto block = [&](const std::string& lang) {
    const size_t a = doc.find("```" + lang + "\n");
    if (a == std::string::npos) return std::string();
    const size_t from = a + lang.size() + 4;
    return doc.substr(from, doc.find("```", from) - from);
  };
  const std::string py = block("python"), r = block("r");
  ASSERT_FALSE(py.empty());
  ASSERT_FALSE(r.empty());
  std::ofstream(d.file("load.py")) << py;
  std::ofstream(d.file("load.R")) << r;
  const int py_rc = std::system(("cd " + q(d.path.string()) + " && '" + std::string(PLM_PYTHON3) +
                                 "' load.py >py.out 2>&1").c_str());
  EXPECT_EQ(py_rc, 0) << slurp(d.file("py.out"));
  EXPECT_NE(slurp(d.file("py.out")).find("21 walkers, 6 participants"), std::string::npos) << slurp(d.file("py.out"));
  if (std::system("command -v Rscript >/dev/null 2>&1") != 0) GTEST_SKIP() << "Rscript not installed: the R snippet is not run";
  const int r_rc = std::system(("cd " + q(d.path.string()) + " && Rscript load.R >r.out 2>&1").c_str());
  EXPECT_EQ(r_rc, 0) << slurp(d.file("r.out"));
  EXPECT_NE(slurp(d.file("r.out")).find("21 walkers, 6 participants"), std::string::npos) << slurp(d.file("r.out"));
  EXPECT_NE(slurp(d.file("r.out")).find("built from git"), std::string::npos);
}
