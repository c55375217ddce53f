// The real plm-analyze executable: bad inputs exit 2 with one line, the
// outputs follow the contract of DESIGN.md.
#include <gtest/gtest.h>

#include <sqlite3.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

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
