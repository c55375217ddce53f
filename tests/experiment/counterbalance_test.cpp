// Counterbalancing across participants: derived seeds, the participant's
// place, the Latin-square plans, and a study of 24 simulated participants run
// as a lab runs it (plm-experiment per participant, then plm-analyze), with
// the balance plm-analyze reports.
#include "experiment/counterbalance.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>
#include <map>
#include <set>

#include <nlohmann/json.hpp>

#include "experiment/study_config.h"
#include "experiment/trial_plan.h"
#include "lab_helpers.h"

using namespace plm::experiment;
using plm::schema::PlannedScreen;

namespace {

std::vector<std::string> ids21() {
  std::vector<std::string> v;
  for (int i = 1; i <= 14; ++i) v.push_back("M" + std::to_string(i));
  for (int i = 1; i <= 7; ++i) v.push_back("F" + std::to_string(i));
  return v;
}

StudyConfig study(const std::string& design, int participants, int trials = 63) {
  StudyConfig c;
  c.trials = trials;
  c.design = design;
  c.seed = 2024;
  c.counterbalancing.scheme = "latin_square";
  c.counterbalancing.participant_count = participants;
  return c;
}

Counterbalance place(const StudyConfig& c, int k) {
  auto a = assign_counterbalance(c, "study.json", "P" + std::to_string(k), k, std::nullopt);
  EXPECT_TRUE(a.ok()) << a.error().to_string();
  return **a;
}

std::string error_of(const StudyConfig& c, const std::string& participant, std::optional<int> index,
                     std::optional<long long> seed = std::nullopt) {
  auto a = assign_counterbalance(c, "study.json", participant, index, seed);
  return a.ok() ? "ok" : a.error().to_string();
}

// Walker -> counts by screen position over the first `n` real screens of each plan.
using PositionCounts = std::map<std::string, std::array<int, 4>>;
void count(PositionCounts& pc, const std::vector<PlannedScreen>& plan, int n) {
  int seen = 0;
  for (const auto& p : plan) {
    if (p.practice || seen++ >= n) continue;
    for (int k = 0; k < 4; ++k) ++pc[p.walkers[size_t(k)]][size_t(k)];
  }
}
// The most any walker's four position counts differ.
int position_spread(const PositionCounts& pc) {
  int worst = 0;
  for (const auto& [id, c] : pc) worst = std::max(worst, *std::max_element(c.begin(), c.end()) - *std::min_element(c.begin(), c.end()));
  return worst;
}

}  // namespace

TEST(Counterbalance, DerivedSeedsAreDisjointAndFixed) {
  std::set<long long> participants, groups;
  for (long long k = 0; k < 5000; ++k) {
    const long long p = derive_seed(2024, SeedDomain::participant, k);
    const long long g = derive_seed(2024, SeedDomain::group, k);
    EXPECT_GE(p, 0);
    EXPECT_GE(g, 0);
    participants.insert(p);
    groups.insert(g);
  }
  EXPECT_EQ(participants.size(), 5000u);
  EXPECT_EQ(groups.size(), 5000u);
  EXPECT_NE(derive_seed(2024, SeedDomain::participant, 0), derive_seed(2025, SeedDomain::participant, 0));
  // Recorded seeds must be redrawable on every build: the derivation is fixed.
  EXPECT_EQ(derive_seed(2024, SeedDomain::participant, 3), derive_seed(2024, SeedDomain::participant, 3));
  EXPECT_EQ(derive_seed(0, SeedDomain::participant, 0), derive_seed(0, SeedDomain::participant, 0));
}

TEST(Counterbalance, PlaceFromTheListOrTheIndex) {
  StudyConfig c = study("random", 0);
  c.counterbalancing.participants = {"P01", "P02", "P03", "P04", "P05", "P06"};
  auto a = assign_counterbalance(c, "study.json", "P06", std::nullopt, std::nullopt);
  ASSERT_TRUE(a.ok()) << a.error().to_string();
  EXPECT_EQ((*a)->participant_index, 5);
  EXPECT_EQ((*a)->group, 1);
  EXPECT_EQ((*a)->rotation, 1);
  EXPECT_EQ((*a)->study_seed, 2024);
  EXPECT_EQ((*a)->session_seed, derive_seed(2024, SeedDomain::participant, 5));
  EXPECT_EQ((*a)->plan_seed, derive_seed(2024, SeedDomain::group, 1));
  // An index alone names the participant from the list.
  auto b = assign_counterbalance(c, "study.json", "", 2, std::nullopt);
  ASSERT_TRUE(b.ok());
  EXPECT_EQ((*b)->participant, "P03");
  // --seed is the study seed.
  EXPECT_EQ((*assign_counterbalance(c, "study.json", "P01", std::nullopt, 7))->study_seed, 7);
  // Without counterbalancing there is no place.
  StudyConfig none;
  auto n = assign_counterbalance(none, "", "P01", std::nullopt, std::nullopt);
  ASSERT_TRUE(n.ok());
  EXPECT_FALSE(n->has_value());

  EXPECT_EQ(error_of(c, "P07", std::nullopt),
            "study.json:key counterbalancing.participants: does not list participant P07 (6 listed); add them to "
            "the list, or pass --participant-index K");
  EXPECT_EQ(error_of(c, "P01", 6), "--participant-index: 6 is out of range: the study names 6 participants (0 to 5)");
  EXPECT_EQ(error_of(c, "P01", 1),
            "study.json:key counterbalancing.participants[1]: is P02, not --participant P01 (without "
            "--participant-index the participant is looked up in the list)");
  EXPECT_EQ(error_of(study("random", 8), "P01", std::nullopt).rfind("--participant-index: required", 0), 0u);
  EXPECT_EQ(error_of(none, "P01", 0).rfind("--participant-index: the study configuration does not counterbalance", 0), 0u);
  StudyConfig unseeded = study("random", 8);
  unseeded.seed.reset();
  EXPECT_EQ(error_of(unseeded, "P01", 0).rfind("study.json:key seed: counterbalancing (latin_square) needs the study's seed", 0), 0u);
}

TEST(Counterbalance, ConfigurationErrorsNameTheKey) {
  auto err = [](const std::string& text) {
    auto r = study_config_from_json(nlohmann::json::parse(text), "study.json");
    return r.ok() ? "ok" : r.error().to_string();
  };
  EXPECT_EQ(err(R"({"counterbalancing": {"scheme": "latin_square", "participant_count": 24}})"), "ok");
  EXPECT_EQ(err(R"({"counterbalancing": {"scheme": "latin"}})"),
            "study.json:key counterbalancing.scheme: expected \"none\" or \"latin_square\"");
  EXPECT_EQ(err(R"({"counterbalancing": {"scheme": "latin_square"}})"),
            "study.json:key counterbalancing.scheme: latin_square needs the study's participants: a participants list "
            "or a participant_count above 0");
  EXPECT_EQ(err(R"({"counterbalancing": {"participants": ["A", "B", "A"]}})"),
            "study.json:key counterbalancing.participants[2]: participant A is listed twice (also at [0])");
  EXPECT_EQ(err(R"({"counterbalancing": {"participants": ["A", ""]}})"),
            "study.json:key counterbalancing.participants[1]: expected a non-empty participant id");
  EXPECT_EQ(err(R"({"counterbalancing": {"participants": ["A", "B"], "participant_count": 3}})"),
            "study.json:key counterbalancing.participant_count: is 3 but participants lists 2; give one of them");
  EXPECT_EQ(err(R"({"counterbalancing": {"participant_count": -1}})"),
            "study.json:key counterbalancing.participant_count: expected an integer in [0, 1000000]");
  EXPECT_EQ(err(R"({"counterbalancing": {"order": 1}})"), "study.json:key counterbalancing.order: unknown key");
  EXPECT_EQ(err(R"({"counterbalancing": []})"), "study.json:key counterbalancing: expected an object, found an array");
  EXPECT_EQ(err(R"({"session_csv": "yes"})"), "study.json:key session_csv: expected true or false, found the string \"yes\"");
}

// A group of four sees the same screens, each participant with the positions
// rotated by its row; start phases and practice screens are its own.
TEST(Counterbalance, LatinSquareRotatesTheGroupsScreens) {
  StudyConfig c = study("random", 8);
  c.practice_trials = 2;
  std::vector<std::vector<PlannedScreen>> plans;
  for (int k = 0; k < 5; ++k) plans.push_back(*make_counterbalanced_plan(c, ids21(), place(c, k)));
  for (const auto& p : plans) ASSERT_EQ(p.size(), size_t(default_slot_count(c) + default_practice_slot_count(c)));
  const int first_real = default_practice_slot_count(c);
  for (int r = 1; r < 4; ++r)
    for (size_t s = size_t(first_real); s < plans[0].size(); ++s) {
      const auto& base = plans[0][s].walkers;
      for (int k = 0; k < 4; ++k) EXPECT_EQ(plans[size_t(r)][s].walkers[size_t((k + r) % 4)], base[size_t(k)]);
      EXPECT_NE(plans[size_t(r)][s].phases, plans[0][s].phases);
    }
  EXPECT_NE(plans[1][0].walkers, plans[0][0].walkers);  // practice: own screens
  // The next group has other screens.
  int same = 0;
  for (size_t s = size_t(first_real); s < plans[0].size(); ++s) {
    std::set<std::string> a(plans[0][s].walkers.begin(), plans[0][s].walkers.end());
    std::set<std::string> b(plans[4][s].walkers.begin(), plans[4][s].walkers.end());
    same += a == b;
  }
  EXPECT_LT(same, 10);
  // The same place gives the same plan.
  auto again = *make_counterbalanced_plan(c, ids21(), place(c, 3));
  for (size_t s = 0; s < again.size(); ++s) EXPECT_EQ(again[s].walkers, plans[3][s].walkers);
}

// The plans alone, over 24 participants of 21 trials: every walker at every
// position equally often (random design; negative control: everyone on index
// 0); the balanced design also evens every cell, and the pairs across the groups.
TEST(Counterbalance, TwentyFourPlansBalancePositionsAcrossParticipants) {
  for (const std::string design : {"random", "balanced"}) {
    StudyConfig c = study(design, 24, 21);
    PositionCounts pc, control;
    std::map<std::pair<std::string, std::string>, int> pairs;
    for (int k = 0; k < 24; ++k) {
      const auto plan = *make_counterbalanced_plan(c, ids21(), place(c, k));
      count(pc, plan, c.trials);
      for (int s = 0; s < c.trials; ++s)
        for (int i = 0; i < 4; ++i)
          for (int j = i + 1; j < 4; ++j)
            ++pairs[std::minmax(plan[size_t(s)].walkers[size_t(i)], plan[size_t(s)].walkers[size_t(j)])];
    }
    EXPECT_EQ(position_spread(pc), 0) << design;
    if (design == "random") {
      for (int k = 0; k < 24; ++k) count(control, *make_counterbalanced_plan(c, ids21(), place(c, 0)), c.trials);
      EXPECT_GT(position_spread(control), 1) << "the negative control must be unbalanced";
    } else {
      // 21 screens show each of the 21 walkers 4 times, once at each position.
      for (const auto& [id, counts] : pc)
        for (int v : counts) EXPECT_EQ(v, 24) << id;
      // 24 x 21 x 6 pair showings over 210 pairs (14.4 each): the chain keeps
      // the groups' blocks within one of even, four participants per group.
      ASSERT_EQ(pairs.size(), 210u);
      int lo = 1 << 30, hi = 0;
      for (const auto& [p, n] : pairs) lo = std::min(lo, n), hi = std::max(hi, n);
      EXPECT_LE(hi - lo, 4);
    }
  }
}

// The study a lab runs: 24 participants named in the study file, each a
// headless plm-experiment run with a simulated observer (in parallel, as 24
// lab PCs would), then plm-analyze over the folder. Every walker appears at
// every screen position equally often within +-1, read from the databases and
// from what plm-analyze reports.
namespace {

struct StudyRun {
  nlohmann::json balance;
  std::string analyze_stdout;
  std::vector<std::string> dbs;
};

StudyRun run_study(const lab::TempDir& t, const std::string& config, const std::vector<std::vector<std::string>>& who) {
  const std::string obs = lab::punctual_observer(t);
  std::vector<pid_t> pids;
  StudyRun r;
  for (size_t k = 0; k < who.size(); ++k) {
    const std::string db = t.file("sessions/S" + std::to_string(k) + ".sqlite");
    r.dbs.push_back(db);
    std::vector<std::string> args = {"--db", db, "--config", config, "--headless", "--simulate", obs};
    args.insert(args.end(), who[k].begin(), who[k].end());
    std::filesystem::create_directories(t.file("sessions"));
    pids.push_back(lab::start(t, lab::kExperiment, args, "p" + std::to_string(k)));
  }
  for (size_t k = 0; k < pids.size(); ++k) {
    lab::Exec e = lab::finish(t, pids[k], "p" + std::to_string(k));
    EXPECT_EQ(e.code, 0) << e.err;
  }
  lab::Exec a = lab::analyze(t, {t.file("sessions"), "--out", t.file("out"), "--include-simulated", "--bootstrap", "20",
                                 "--split-half", "20", "--triangle-null", "10"});
  EXPECT_EQ(a.code, 0) << a.err;
  r.analyze_stdout = a.out;
  const nlohmann::json summary = nlohmann::json::parse(lab::slurp(t.file("out/summary.json")), nullptr, false);
  if (summary.is_object() && summary.contains("balance")) r.balance = summary["balance"];
  return r;
}

// Per walker, the counts by screen position of the answered real trials in the databases.
PositionCounts counts_from_databases(const std::vector<std::string>& dbs) {
  PositionCounts pc;
  for (const auto& f : dbs) {
    auto db = plm::schema::SessionDb::open_read_only(f);
    EXPECT_TRUE(db.ok()) << db.error().to_string();
    if (!db) continue;
    const auto attempts = *db->attempts();
    for (const auto& a : attempts)
      if (!a.practice && a.outcome == plm::schema::Outcome::answered)
        for (int k = 0; k < 4; ++k) ++pc[a.walkers[size_t(k)]][size_t(k)];
  }
  return pc;
}

std::string balance_line(const std::string& analyze_stdout) {
  const size_t at = analyze_stdout.find("balance: ");
  return at == std::string::npos ? "" : analyze_stdout.substr(at, analyze_stdout.find('\n', at) - at);
}

}  // namespace

TEST(CounterbalanceStudy, TwentyFourParticipantsSeeEveryWalkerAtEveryPositionWithinOne) {
  lab::TempDir t;
  // 21 trials (a third of the paper's 63) keep the 24 sessions within seconds.
  nlohmann::json cfg = {{"seed", 2024}, {"trials", 21}, {"counterbalancing", {{"scheme", "latin_square"}, {"participants", nlohmann::json::array()}}}};
  std::vector<std::vector<std::string>> who;
  for (int k = 1; k <= 24; ++k) {
    const std::string id = std::string("P") + (k < 10 ? "0" : "") + std::to_string(k);
    cfg["counterbalancing"]["participants"].push_back(id);
    who.push_back({"--participant", id});  // looked up in the list
  }
  const std::string config = t.write("study.json", cfg.dump(1));
  const StudyRun r = run_study(t, config, who);

  const PositionCounts pc = counts_from_databases(r.dbs);
  ASSERT_EQ(pc.size(), 21u);
  for (const auto& [id, c] : pc)
    EXPECT_LE(*std::max_element(c.begin(), c.end()) - *std::min_element(c.begin(), c.end()), 1)
        << id << ": " << c[0] << " " << c[1] << " " << c[2] << " " << c[3];
  // Each session records its place; the indices cover the list once.
  std::set<int> indices;
  for (const auto& f : r.dbs) {
    auto s = *plm::schema::SessionDb::open_read_only(f)->session();
    ASSERT_TRUE(s.participant_index.has_value());
    EXPECT_EQ(s.counterbalancing, "latin_square");
    EXPECT_EQ(s.study_seed, 2024);
    EXPECT_EQ(s.seed, derive_seed(2024, SeedDomain::participant, *s.participant_index));
    EXPECT_EQ(s.participant, cfg["counterbalancing"]["participants"][size_t(*s.participant_index)]);
    EXPECT_EQ(s.position_rotation, *s.participant_index % 4);
    indices.insert(*s.participant_index);
  }
  EXPECT_EQ(indices.size(), 24u);

  // What plm-analyze reports agrees.
  ASSERT_TRUE(r.balance.is_object()) << r.analyze_stdout;
  EXPECT_LE(r.balance["position_spread"].get<int>(), 1);
  EXPECT_EQ(r.balance["trials"].get<int>(), 24 * 21);
  for (const auto& [id, c] : pc) EXPECT_EQ(r.balance["position_counts"][id].get<std::vector<int>>(), std::vector<int>(c.begin(), c.end())) << id;
  EXPECT_EQ(r.balance["counterbalancing"]["counterbalanced"], 24);
  EXPECT_EQ(r.balance["counterbalancing"]["complete_groups"], 6);
  EXPECT_TRUE(r.balance["counterbalancing"]["repeated_indices"].empty());
  std::cout << "[ balance  ] 24 participants, latin_square, random design: plm-analyze reports position_spread "
            << r.balance["position_spread"] << " (cells " << r.balance["cell_min"] << " to " << r.balance["cell_max"]
            << ", pair_spread " << r.balance["pair_spread"] << ")\n[ balance  ] " << balance_line(r.analyze_stdout)
            << "\n";
  EXPECT_NE(balance_line(r.analyze_stdout), "");
}

// Negative control: the same study with every participant given index 0 (the
// same plan for all): plm-analyze reports a spread far beyond +-1.
TEST(CounterbalanceStudy, NegativeControlEveryoneOnIndexZeroIsUnbalanced) {
  lab::TempDir t;
  const std::string config = t.write(
      "study.json", R"({"seed": 2024, "trials": 21, "counterbalancing": {"scheme": "latin_square", "participant_count": 24}})");
  std::vector<std::vector<std::string>> who;
  for (int k = 0; k < 24; ++k) who.push_back({"--participant", "C" + std::to_string(k), "--participant-index", "0"});
  const StudyRun r = run_study(t, config, who);
  const PositionCounts pc = counts_from_databases(r.dbs);
  EXPECT_GT(position_spread(pc), 1);
  ASSERT_TRUE(r.balance.is_object()) << r.analyze_stdout;
  EXPECT_EQ(r.balance["position_spread"].get<int>(), position_spread(pc));
  EXPECT_GT(r.balance["position_spread"].get<int>(), 1);
  EXPECT_EQ(r.balance["counterbalancing"]["repeated_indices"], nlohmann::json::array({0}));
  std::cout << "[ balance  ] negative control (24 x index 0): position_spread " << r.balance["position_spread"]
            << "\n[ balance  ] " << balance_line(r.analyze_stdout) << "\n";
}

// Bad counterbalancing input on the command line: exit 2, one line naming the
// place and the problem, no database left behind.
TEST(CounterbalanceStudy, BadPlacesExitTwoWithOneLine) {
  lab::TempDir t;
  const std::string obs = lab::punctual_observer(t);
  const std::string listed = t.write("listed.json", R"({"seed": 1, "trials": 2, "counterbalancing": {"scheme": "latin_square", "participants": ["A", "B"]}})");
  const std::string counted = t.write("counted.json", R"({"seed": 1, "trials": 2, "counterbalancing": {"scheme": "latin_square", "participant_count": 4}})");
  const std::string unseeded = t.write("unseeded.json", R"({"trials": 2, "counterbalancing": {"scheme": "latin_square", "participant_count": 4}})");
  const std::string plain = t.write("plain.json", R"({"trials": 2})");
  const std::string broken = t.write("broken.json", R"({"counterbalancing": {"scheme": "latin_square", "participants": ["A", "A"]}})");
  const std::string csv = t.write("csv.json", R"({"session_csv": "no"})");
  struct Case {
    std::vector<std::string> args;
    std::string expect;
  };
  const std::vector<Case> cases = {
      {{"--participant", "C", "--config", listed}, listed + ":key counterbalancing.participants: does not list participant C"},
      {{"--participant", "A", "--config", listed, "--participant-index", "1"}, listed + ":key counterbalancing.participants[1]: is B, not --participant A"},
      {{"--participant", "A", "--config", counted}, "--participant-index: required"},
      {{"--participant", "A", "--config", counted, "--participant-index", "4"}, "--participant-index: 4 is out of range"},
      {{"--participant", "A", "--config", counted, "--participant-index", "-1"}, "--participant-index"},
      {{"--participant", "A", "--config", unseeded, "--participant-index", "0"}, unseeded + ":key seed: counterbalancing (latin_square) needs the study's seed"},
      {{"--participant", "A", "--config", plain, "--participant-index", "0"}, "--participant-index: the study configuration does not counterbalance"},
      {{"--participant", "A", "--config", broken}, broken + ":key counterbalancing.participants[1]: participant A is listed twice"},
      {{"--participant", "A", "--config", csv}, csv + ":key session_csv: expected true or false, found the string \"no\""},
  };
  for (const auto& c : cases) {
    std::vector<std::string> args = {"--db", t.file("x.sqlite"), "--headless", "--simulate", obs};
    args.insert(args.end(), c.args.begin(), c.args.end());
    lab::Exec r = lab::experiment(t, args);
    EXPECT_EQ(r.code, 2) << c.expect << ": " << r.err;
    EXPECT_EQ(lab::lines(r.err), 1) << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(t.file("x.sqlite"))) << c.expect;
  }
  // An index alone names the listed participant.
  lab::Exec ok = lab::experiment(t, {"--db", t.file("b.sqlite"), "--headless", "--simulate", obs, "--config", listed,
                                     "--participant-index", "1"});
  ASSERT_EQ(ok.code, 0) << ok.err;
  EXPECT_EQ(plm::schema::SessionDb::open_read_only(t.file("b.sqlite"))->session()->participant, "B");
}
