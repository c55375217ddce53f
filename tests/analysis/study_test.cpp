// Session databases built through the schema layer, read back by the loader:
// exact counts, duplicates once, missing stays missing, inclusion rules, export, merge.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "analysis/inclusion.h"
#include "analysis/report_writer.h"
#include "analysis/session_loader.h"
#include "analysis/session_merge.h"
#include "analysis/study_analysis.h"
#include "analysis/trial_export.h"
#include "cli_helpers.h"
#include "sim_study.h"

namespace pa = plm::analysis;
namespace fs = std::filesystem;
using pa::Choice;
using plm::schema::SessionStatus;

namespace {

using plm::analysis::testing::TempDir;

using plm::analysis::testing::trial;

// The hand-counted case: 5 walkers, three answered trials over W0..W3.
const std::vector<Choice> kHand = {trial({0, 1, 2, 3}, 0, 1), trial({3, 2, 1, 0}, 1, 0), trial({2, 0, 3, 1}, 2, 3)};

std::string write(const TempDir& d, const std::string& name, const std::string& participant,
                  const std::vector<Choice>& c, int timeout_every = 0, SessionStatus st = SessionStatus::completed,
                  const std::string& hash = "hash-default", int n = 5) {
  const std::string path = d.file(name);
  const std::string err = pa::testing::write_session(path, pa::testing::session_info(participant, n, 2, hash), c,
                                                     timeout_every, st);
  EXPECT_EQ(err, "");
  return path;
}

struct Pipeline {
  pa::Study study;
  pa::Selection sel;
  pa::StudyAnalysis a;
};

Pipeline run(const std::vector<std::string>& inputs, const pa::InclusionOptions& inc = {}) {
  auto st = pa::load_study(inputs);
  EXPECT_TRUE(st.ok()) << (st.ok() ? "" : st.error().to_string());
  Pipeline p{std::move(*st), {}, {}};
  auto sel = pa::select_trials(p.study, inc);
  EXPECT_TRUE(sel.ok()) << (sel.ok() ? "" : sel.error().to_string());
  p.sel = std::move(*sel);
  std::vector<std::string> labels;
  for (const auto& w : p.study.walkers) labels.push_back(w.label);
  pa::AnalysisOptions o;
  o.bootstrap_repeats = o.split_half_repeats = 50;
  p.a = pa::analyse(static_cast<int>(p.study.walkers.size()), static_cast<int>(p.sel.participants.size()),
                    p.sel.choices, labels, o);
  return p;
}

}  // namespace

TEST(Study, HandCountedDatabaseGivesExactMatrix) {
  TempDir d;
  // A timeout before every 2nd trial: timeouts must not count.
  const std::string f = write(d, "p1.sqlite", "P01", kHand, 2);
  Pipeline p = run({f});
  ASSERT_EQ(p.study.walkers.size(), 5u);
  EXPECT_EQ(p.study.walkers[0].id, "W0");
  EXPECT_EQ(p.study.walkers[0].label, "a");
  EXPECT_EQ(p.sel.choices.size(), 3u);
  EXPECT_EQ(p.a.counts.shown(0, 1), 3);
  EXPECT_EQ(p.a.counts.chosen(0, 1), 2);
  EXPECT_EQ(p.a.counts.chosen(2, 3), 1);
  EXPECT_EQ(p.a.counts.shown(0, 4), 0);
  EXPECT_DOUBLE_EQ(p.a.difference(0, 1), 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(p.a.difference(2, 3), 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(p.a.difference(1, 3), 1.0);
  EXPECT_TRUE(std::isnan(p.a.difference(4, 2)));
  ASSERT_EQ(p.sel.stats.size(), 1u);
  EXPECT_EQ(p.sel.stats[0].answered, 3);
  EXPECT_EQ(p.sel.stats[0].timeouts, 1);

  pa::InclusionOptions inc;
  pa::AnalysisOptions opt;
  const pa::AnalysedStudy s{p.study, p.sel, p.a, inc, opt};
  const nlohmann::json m = pa::matrix_json(s);
  // The contract keys of docs/plm-analyze.md, all present; extras only from the documented list.
  const std::set<std::string> contract = {"walkers", "labels", "difference", "shown", "chosen",
                                          "triangle_inequality", "pca", "kmeans", "sessions"};
  const std::set<std::string> extras = {"stimulus_set_hash", "stimulus_set_name", "reliability", "software_version"};
  std::set<std::string> keys;
  for (auto it = m.begin(); it != m.end(); ++it) keys.insert(it.key());
  for (const auto& k : contract) EXPECT_TRUE(keys.count(k)) << k;
  for (const auto& k : keys) EXPECT_TRUE(contract.count(k) || extras.count(k)) << "unexpected key " << k;
  EXPECT_EQ(m["triangle_inequality"].size(), 7u);
  for (const char* k : {"satisfied", "total", "fraction", "null_fraction", "null_interval", "null_permutations", "null_p"})
    EXPECT_TRUE(m["triangle_inequality"].contains(k)) << k;
  for (const char* k : {"order", "scores", "explained_variance"}) EXPECT_TRUE(m["pca"].contains(k)) << k;
  for (const char* k : {"labels", "membership", "seed"}) EXPECT_TRUE(m["kmeans"].contains(k)) << k;
  EXPECT_EQ(m["walkers"], nlohmann::json({"W0", "W1", "W2", "W3", "W4"}));
  EXPECT_EQ(m["labels"]["W4"], "b");
  EXPECT_TRUE(m["difference"][0][4].is_null());  // missing: null, never 0
  EXPECT_TRUE(m["difference"][4][0].is_null());
  EXPECT_EQ(m["difference"][4][4], 0.0);
  EXPECT_DOUBLE_EQ(m["difference"][0][1].get<double>(), 1.0 / 3.0);
  EXPECT_EQ(m["shown"][0][4], 0);
  EXPECT_EQ(m["chosen"][1][0], 2);
  EXPECT_EQ(m["sessions"].size(), 1u);
  EXPECT_EQ(m["triangle_inequality"]["total"], 3 * 4);  // only triples within W0..W3

  const std::string csv = pa::matrix_csv({"W0", "W1", "W2", "W3", "W4"}, p.a.difference);
  std::istringstream in(csv);
  std::string header, row0;
  std::getline(in, header);
  std::getline(in, row0);
  EXPECT_EQ(header, "walker,W0,W1,W2,W3,W4");
  EXPECT_EQ(row0, "W0,0,0.3333333333,1,1,");  // the missing cell is empty
}

TEST(Study, ReportReadsTheTriangleAgainstItsNull) {
  TempDir d;
  Pipeline p = run({write(d, "p1.sqlite", "P01", kHand)});
  const pa::InclusionOptions inc;
  const pa::AnalysisOptions opt;
  // The three readings: inside the null, above it, below it.
  struct Case { double observed, null, lo, hi, p; const char* says; };
  const Case cases[] = {{0.986, 0.979, 0.971, 0.986, 0.21, "97.9 % [97.1, 98.6] (p = 0.210, 200 permutations): random answers do as well"},
                        {0.995, 0.979, 0.971, 0.986, 0.005, "(p = 0.005, 200 permutations): above what random answers give"},
                        {0.988, 1.0, 1.0, 1.0, 1.0, "100.0 % in all 200 permutations (p = 1.000): below random answers"}};
  for (const Case& c : cases) {
    p.a.triangle.fraction = c.observed;
    p.a.triangle_null.permutations = 200;
    p.a.triangle_null.fraction = c.null;
    p.a.triangle_null.lo = c.lo;
    p.a.triangle_null.hi = c.hi;
    p.a.triangle_null.p = c.p;
    p.a.triangle_null.fractions = {c.lo, c.null, c.hi};
    const std::string html = pa::report_html(pa::AnalysedStudy{p.study, p.sel, p.a, inc, opt}, {});
    EXPECT_NE(html.find("under random answers on the same trials"), std::string::npos);
    EXPECT_NE(html.find(c.says), std::string::npos) << c.says;
  }
}

TEST(Study, SameSessionTwiceCountsOnce) {
  TempDir d;
  const std::string f = write(d, "p1.sqlite", "P01", kHand);
  fs::create_directories(d.path / "copy");
  fs::copy_file(f, d.file("copy/p1-backup.sqlite"));
  Pipeline once = run({f});
  Pipeline twice = run({f, d.file("copy")});
  EXPECT_EQ(twice.study.sessions.size(), 1u);
  EXPECT_EQ(twice.sel.choices.size(), 3u);
  EXPECT_EQ(twice.a.counts.shown, once.a.counts.shown);
  ASSERT_EQ(twice.study.warnings.size(), 1u);
  EXPECT_NE(twice.study.warnings[0].find("counted once"), std::string::npos);
}

TEST(Study, IncompleteSessionsAndExclusions) {
  TempDir d;
  const std::string done = write(d, "p1.sqlite", "P01", kHand);
  const std::string crashed = write(d, "p2.sqlite", "P02", kHand, 0, SessionStatus::crashed);
  const std::string slow = write(d, "p3.sqlite", "P03", kHand);
  Pipeline def = run({done, crashed});
  EXPECT_EQ(def.sel.sessions.size(), 1u);
  ASSERT_EQ(def.sel.exclusions.size(), 1u);
  EXPECT_EQ(def.sel.exclusions[0].participant, "P02");
  EXPECT_NE(def.sel.exclusions[0].reason.find("crashed"), std::string::npos);

  pa::InclusionOptions inc;
  inc.include_incomplete = true;
  Pipeline all = run({done, crashed}, inc);
  EXPECT_EQ(all.sel.sessions.size(), 2u);
  EXPECT_EQ(all.a.counts.shown(0, 1), 6);

  inc.exclude = {"P01"};
  Pipeline ex = run({done, crashed, slow}, inc);
  EXPECT_EQ(ex.sel.participants, (std::vector<std::string>{"P02", "P03"}));

  // Criteria: the written RTs are about 2 s; a 1.5 s ceiling excludes everyone but is recorded.
  pa::InclusionOptions crit;
  crit.max_median_rt_s = 1.5;
  auto st = pa::load_study({done});
  auto sel = pa::select_trials(*st, crit);
  ASSERT_FALSE(sel.ok());  // nothing left
  crit.max_median_rt_s = 5.0;
  crit.max_timeout_share = 0.0;
  const std::string timeouts = write(d, "p4.sqlite", "P04", kHand, 1);
  Pipeline c = run({done, timeouts}, crit);
  EXPECT_EQ(c.sel.participants, (std::vector<std::string>{"P01"}));
  ASSERT_EQ(c.sel.exclusions.size(), 1u);
  EXPECT_NE(c.sel.exclusions[0].reason.find("timeout share"), std::string::npos);
}

TEST(Study, MixedStimulusSetsAreRefusedNamingTheFiles) {
  TempDir d;
  const std::string a = write(d, "a.sqlite", "P01", kHand, 0, SessionStatus::completed, "hash-one");
  const std::string b = write(d, "b.sqlite", "P02", kHand, 0, SessionStatus::completed, "hash-two");
  auto st = pa::load_study({a, b});
  ASSERT_FALSE(st.ok());
  const std::string e = st.error().to_string();
  EXPECT_NE(e.find("mixed stimulus sets"), std::string::npos);
  EXPECT_NE(e.find("a.sqlite"), std::string::npos);
  EXPECT_NE(e.find("b.sqlite"), std::string::npos);
  EXPECT_EQ(e.find('\n'), std::string::npos);
}

TEST(Study, TidyExportHasTheContractColumnsAndTimeoutRows) {
  TempDir d;
  const std::string f = write(d, "p1.sqlite", "P01", kHand, 2);
  auto st = pa::load_study({f});
  ASSERT_TRUE(st.ok());
  std::istringstream in(pa::tidy_trials_csv(*st));
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line.rfind("session_uuid,participant,trial,attempt,outcome,top_left,top_right,bottom_left,bottom_right,"
                       "chosen_1,chosen_2,rt_ms,first_click_ms,dropped_frames",
                       0),
            0u);
  std::vector<std::string> rows;
  while (std::getline(in, line)) rows.push_back(line);
  ASSERT_EQ(rows.size(), 4u);  // 3 answered + 1 timeout
  const std::string uuid = st->sessions[0].info.uuid;
  EXPECT_EQ(rows[0], uuid + ",P01,1,1,answered,W0,W1,W2,W3,W0,W1,2000.0,1000.0,1,0,completed,simulated");
  EXPECT_EQ(rows[1], uuid + ",P01,2,1,timeout,W3,W2,W1,W0,,,,,0,0,completed,simulated");
  EXPECT_EQ(rows[2].substr(0, uuid.size() + 24), uuid + ",P01,2,2,answered,W3,W2,");
}

TEST(Study, MergeHoldsEveryDistinctSessionOnce) {
  TempDir d;
  const std::string a = write(d, "a.sqlite", "P01", kHand);
  const std::string b = write(d, "b.sqlite", "P02", kHand, 2);
  auto r = pa::merge_sessions({a, b, a}, d.file("all.sqlite"));
  ASSERT_TRUE(r.ok()) << r.error().to_string();
  EXPECT_EQ(r->sessions, 2);
  Pipeline merged = run({d.file("all.sqlite")});
  Pipeline separate = run({a, b});
  EXPECT_EQ(merged.study.sessions.size(), 2u);
  EXPECT_EQ(merged.a.counts.shown, separate.a.counts.shown);
  EXPECT_EQ(merged.a.counts.chosen, separate.a.counts.chosen);
  // The merged file and one of its sources together: still two sessions.
  Pipeline both = run({d.file("all.sqlite"), b});
  EXPECT_EQ(both.study.sessions.size(), 2u);
  // An existing output is refused, not overwritten.
  EXPECT_FALSE(pa::merge_sessions({a}, d.file("all.sqlite")).ok());
}

TEST(Study, SimulatedStudyRecoversPlantedGroups) {
  TempDir d;
  const Eigen::MatrixXd planted = pa::testing::planted_two_groups(12, 5, 3);
  std::vector<std::string> files;
  for (int p = 0; p < 12; ++p) {
    const auto c = pa::testing::simulate_choices(planted, 1, 63, 0.03, 100 + p);
    const std::string path = d.file("P" + std::to_string(p) + ".sqlite");
    ASSERT_EQ(pa::testing::write_session(path, pa::testing::session_info("P" + std::to_string(p), 12, 5), c, 9), "");
    files.push_back(path);
  }
  Pipeline s = run({d.path.string()});
  EXPECT_EQ(s.sel.participants.size(), 12u);
  ASSERT_TRUE(s.a.agreement.available);
  EXPECT_EQ(s.a.agreement.agreeing, 12);
  EXPECT_GT(s.a.split_half.spearman_brown, 0.8);
}
