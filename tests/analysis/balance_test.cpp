// The balance a study achieved (analysis/balance.h) and the participants'
// demographics (analysis/demographics_summary.h), from session databases
// written through the schema layer: hand-counted cases, then summary.json,
// the report and the tidy export carrying them.
#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>

#include "analysis/balance.h"
#include "analysis/demographics_summary.h"
#include "analysis/inclusion.h"
#include "analysis/report_writer.h"
#include "analysis/session_loader.h"
#include "analysis/study_analysis.h"
#include "analysis/trial_export.h"
#include "cli_helpers.h"
#include "sim_study.h"

namespace pa = plm::analysis;
namespace fs = std::filesystem;
using pa::Choice;
using nlohmann::json;

namespace {

using plm::analysis::testing::TempDir;

Choice shown(std::array<int, 4> s) { return Choice{0, s, s[0], s[1]}; }

// A completed session of 5 walkers W0..W4 with these screens (every 2nd trial
// after a timeout), its place and answers.
std::string write(const TempDir& d, const std::string& participant, const std::vector<Choice>& c,
                  std::optional<int> index, const std::string& demographics = "") {
  plm::schema::SessionInfo info = pa::testing::session_info(participant, 5, 2);
  info.participant_index = index;
  if (index) info.counterbalancing = "latin_square";
  info.demographics_json = demographics;
  const std::string path = d.file(participant + ".sqlite");
  EXPECT_EQ(pa::testing::write_session(path, info, c, 2), "");
  return path;
}

struct Loaded {
  pa::Study study;
  pa::Selection sel;
};

Loaded load(const std::vector<std::string>& files) {
  auto st = pa::load_study(files);
  EXPECT_TRUE(st.ok()) << (st.ok() ? "" : st.error().to_string());
  Loaded l{std::move(*st), {}};
  pa::InclusionOptions inc;
  inc.include_simulated = true;
  auto sel = pa::select_trials(l.study, inc);
  EXPECT_TRUE(sel.ok()) << (sel.ok() ? "" : sel.error().to_string());
  l.sel = std::move(*sel);
  return l;
}

}  // namespace

TEST(Balance, HandCountedPositionsPairsAndPlaces) {
  TempDir d;
  // Participant 1 sees participant 0's screens rotated by one position.
  const std::string a = write(d, "A", {shown({0, 1, 2, 3}), shown({1, 2, 3, 4})}, 0);
  const std::string b = write(d, "B", {shown({3, 0, 1, 2}), shown({4, 1, 2, 3})}, 1);
  const Loaded l = load({a, b});
  const pa::StudyBalance bal = pa::study_balance(l.study, l.sel);
  EXPECT_EQ(bal.trials, 4);  // the timeouts do not count
  // W0: A trial 1 at top_left, B trial 1 at top_right.
  EXPECT_EQ(bal.position_counts[0], (std::array<int, 4>{1, 1, 0, 0}));
  // W1: top_right (A 1), top_left (A 2), bottom_left (B 1), top_right (B 2).
  EXPECT_EQ(bal.position_counts[1], (std::array<int, 4>{1, 2, 1, 0}));
  EXPECT_EQ(bal.position_counts[4], (std::array<int, 4>{1, 0, 0, 1}));
  EXPECT_EQ(bal.appearances, (std::vector<int>{2, 4, 4, 4, 2}));
  EXPECT_EQ(bal.position_spread, 2);  // W1: 2 at top_right, 0 at bottom_right
  EXPECT_EQ(bal.worst_walker, 1);
  EXPECT_EQ(bal.cell_min, 0);
  EXPECT_EQ(bal.cell_max, 2);
  EXPECT_EQ(bal.pair_min, 0);  // W0 and W4 never met
  EXPECT_EQ(bal.pair_max, 4);  // W1, W2 and W3 met on every screen
  EXPECT_EQ(bal.counterbalanced, 2);
  EXPECT_EQ(bal.participant_indices, (std::vector<int>{0, 1}));
  EXPECT_EQ(bal.schemes, (std::vector<std::string>{"latin_square"}));
  EXPECT_EQ(bal.complete_groups, 0);
  EXPECT_TRUE(bal.repeated_indices.empty());
  const json j = pa::to_json(bal, {"W0", "W1", "W2", "W3", "W4"});
  EXPECT_EQ(j["position_counts"]["W1"], json::parse("[1, 2, 1, 0]"));
  EXPECT_EQ(j["position_spread"], 2);
  EXPECT_EQ(j["worst_walker"], "W1");
  EXPECT_EQ(j["cell_spread"], 2);
  EXPECT_EQ(j["pair_spread"], 4);
  EXPECT_EQ(j["appearance_spread"], 2);
}

TEST(Balance, CompleteGroupsRepeatedIndicesAndSessionsWithoutAPlace) {
  TempDir d;
  std::vector<std::string> files;
  for (int k : {0, 1, 2, 3, 5, 5})
    files.push_back(write(d, "P" + std::to_string(files.size()), {shown({0, 1, 2, 3})}, k));
  files.push_back(write(d, "Q", {shown({0, 1, 2, 3})}, std::nullopt));
  const Loaded l = load(files);
  const pa::StudyBalance bal = pa::study_balance(l.study, l.sel);
  EXPECT_EQ(bal.sessions, 7);
  EXPECT_EQ(bal.counterbalanced, 6);
  EXPECT_EQ(bal.complete_groups, 1);
  EXPECT_EQ(bal.repeated_indices, (std::vector<int>{5}));
  // The same screen seven times at the same positions: as unbalanced as it gets.
  EXPECT_EQ(bal.position_spread, 7);
  EXPECT_NE(pa::balance_sentence(bal).find("6 of 7 sessions counterbalanced (latin_square, 1 complete groups of 4, 1 "
                                           "indices repeated)"),
            std::string::npos)
      << pa::balance_sentence(bal);
}

TEST(DemographicsSummary, SummaryCountsValuesAndNumbersAsMinMedianMax) {
  TempDir d;
  const std::vector<Choice> c = {shown({0, 1, 2, 3})};
  std::vector<std::string> files = {
      write(d, "A", c, std::nullopt, R"({"age":19,"gender":"female","handedness":"right"})"),
      write(d, "B", c, std::nullopt, R"({"age":30,"gender":"male","handedness":null})"),
      write(d, "C", c, std::nullopt, R"({"age":61.5,"gender":"female","handedness":"left"})"),
      write(d, "D", c, std::nullopt, "")};
  const Loaded l = load(files);
  const pa::Demographics demo = pa::study_demographics(l.study);
  EXPECT_EQ(demo.fields, (std::vector<std::string>{"age", "gender", "handedness"}));
  EXPECT_EQ(pa::demographic_cell(demo, "C", "age"), "61.5");
  EXPECT_EQ(pa::demographic_cell(demo, "B", "handedness"), "");
  EXPECT_EQ(pa::demographic_cell(demo, "D", "age"), "");
  const json s = pa::demographics_summary(demo, {"A", "B", "C", "D"});
  EXPECT_EQ(s["age"], json::parse(R"({"kind": "number", "n": 3, "missing": 1, "min": 19, "median": 30, "max": 61.5})"));
  EXPECT_EQ(s["gender"], json::parse(R"({"kind": "counts", "n": 3, "missing": 1, "counts": {"female": 2, "male": 1}})"));
  EXPECT_EQ(s["handedness"]["missing"], 2);
  const auto lines = pa::demographics_lines(s, demo.fields);
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[0], "age: 3 answered, min 19, median 30, max 61.5; 1 no answer");
  EXPECT_EQ(lines[1], "gender: female 2, male 1; 1 no answer");
  EXPECT_EQ(pa::demographics_lines(pa::demographics_summary(demo, {"D"}), demo.fields)[1], "gender: no answers");
}

// What plm-analyze writes: summary.json's balance, demographics and
// per-participant answers; the report's participant table gains a column per
// field; the tidy export appends demo_<field> after the contract's columns.
TEST(DemographicsSummary, SummaryReportAndExportCarryThem) {
  TempDir d;
  const std::vector<std::string> files = {
      write(d, "A", {shown({0, 1, 2, 3}), shown({4, 0, 1, 2})}, 0, R"({"age":22,"vision":"normal"})"),
      write(d, "B", {shown({3, 0, 1, 2}), shown({2, 4, 0, 1})}, 1, R"({"age":40,"vision":"other"})"),
      write(d, "C", {shown({1, 2, 3, 4}), shown({0, 2, 4, 1})}, std::nullopt)};
  const Loaded l = load(files);
  std::vector<std::string> labels(5, "");
  pa::AnalysisOptions o;
  o.bootstrap_repeats = o.split_half_repeats = 10;
  o.triangle_null_permutations = 5;
  const pa::StudyAnalysis a = pa::analyse(5, int(l.sel.participants.size()), l.sel.choices, labels, o);
  pa::InclusionOptions inc;
  inc.include_simulated = true;
  const pa::AnalysedStudy s{l.study, l.sel, a, inc, o, nullptr};
  const json sum = pa::summary_json(s);
  ASSERT_TRUE(sum.contains("balance"));
  EXPECT_EQ(sum["balance"]["trials"], 6);
  EXPECT_EQ(sum["balance"]["counterbalancing"]["participant_indices"], json::parse("[0, 1]"));
  EXPECT_EQ(sum["demographics"]["fields"], json::parse(R"(["age", "vision"])"));
  EXPECT_EQ(sum["demographics"]["summary"]["age"]["median"], 31);
  for (const auto& row : sum["participants"]) {
    if (row["participant"] == "A") {
      EXPECT_EQ(row["demographics"], json::parse(R"({"age": 22, "vision": "normal"})"));
    }
    if (row["participant"] == "C") {
      EXPECT_TRUE(row["demographics"].is_null());
    }
  }
  for (const auto& row : sum["sessions"]) {
    if (row["participant"] == "B") {
      EXPECT_EQ(row["participant_index"], 1);
    }
    if (row["participant"] == "C") {
      EXPECT_TRUE(row["participant_index"].is_null());
    }
  }
  const std::string html = pa::report_html(s, {});
  EXPECT_NE(html.find("<th>excluded</th><th>age</th><th>vision</th></tr>"), std::string::npos);
  EXPECT_NE(html.find("<td>40</td><td>other</td></tr>"), std::string::npos);
  EXPECT_NE(html.find("id=\"balance\""), std::string::npos);
  EXPECT_NE(html.find("<li>vision: normal 1, other 1; 1 no answer</li>"), std::string::npos);

  std::istringstream csv(pa::tidy_trials_csv(l.study));
  std::string header, row;
  std::getline(csv, header);
  EXPECT_EQ(header, std::string(pa::kTidyColumns) + ",practice,session_status,input_method,demo_age,demo_vision");
  int a_rows = 0, c_rows = 0;
  while (std::getline(csv, row)) {
    if (row.find(",A,") != std::string::npos) a_rows += row.size() > 10 && row.substr(row.size() - 10) == ",22,normal";
    if (row.find(",C,") != std::string::npos) c_rows += row.substr(row.size() - 2) == ",,";
  }
  EXPECT_EQ(a_rows, 3);  // 2 answered + 1 timeout
  EXPECT_EQ(c_rows, 3);
}
