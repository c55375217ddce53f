// plm-fit as a user runs it: bad inputs exit 2 with one line naming the file;
// a small real fit writes the table, metric files and report.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>

#include "metric/metric.h"
#include "plot/svg_check.h"
#include "stimuli/stimulus_set.h"
#include "stimuli/procedural_walker.h"

namespace {

namespace fs = std::filesystem;
const std::string kFit = PLM_BINARY_DIR "/metric/plm-fit";

struct CliRun {
  int code;
  std::string out, err;
};

CliRun run(const std::string& args) {
  static int n = 0;
  const fs::path dir = fs::temp_directory_path() / ("plm_metric_cli_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string o = (dir / ("out" + std::to_string(n))).string(), e = (dir / ("err" + std::to_string(n++))).string();
  const int status = std::system((kFit + " " + args + " >" + o + " 2>" + e).c_str());
  auto slurp = [](const std::string& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  };
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(o), slurp(e)};
}

fs::path temp(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("plm_metric_cli_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir / name;
}

void write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

// A valid 21×21 matrix over default21 ids with a few missing pairs.
nlohmann::json valid_matrix() {
  nlohmann::json j;
  std::vector<std::string> ids;
  for (int i = 1; i <= 14; ++i) ids.push_back("M" + std::to_string(i));
  for (int i = 1; i <= 7; ++i) ids.push_back("F" + std::to_string(i));
  j["walkers"] = ids;
  nlohmann::json d = nlohmann::json::array();
  for (int a = 0; a < 21; ++a) {
    nlohmann::json row = nlohmann::json::array();
    for (int b = 0; b < 21; ++b) {
      if (a == b) row.push_back(0.0);
      else if ((a == 0 && b == 5) || (a == 5 && b == 0)) row.push_back(nullptr);
      else row.push_back(0.3 + 0.4 * std::abs(std::sin(0.7 * (a + 1) * (b + 1))) * ((a < 14) != (b < 14) ? 1.0 : 0.5));
    }
    d.push_back(row);
  }
  j["difference"] = d;
  return j;
}

void expect_one_line_error(const CliRun& r, const std::string& file, const std::string& what) {
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find(file), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(what), std::string::npos) << r.err;
}

TEST(PlmFitCli, HelpAndVersion) {
  EXPECT_EQ(run("--help").code, 0);
  const CliRun v = run("--version");
  EXPECT_EQ(v.code, 0);
  EXPECT_NE(v.out.find("plm-fit"), std::string::npos);
}

// The convention of the four tools: NAME VERSION, plain decimal seeds, the
// closest name for a typo, defaults in --help.
TEST(PlmFitCli, CommandLineConvention) {
  const CliRun v = run("--version");
  EXPECT_EQ(v.out.rfind("plm-fit ", 0), 0u) << v.out;  // NAME VERSION, one line
  EXPECT_EQ(std::count(v.out.begin(), v.out.end(), '\n'), 1) << v.out;
  const CliRun help = run("--help");
  EXPECT_NE(help.out.find("=1000"), std::string::npos) << help.out;      // --starts
  EXPECT_NE(help.out.find("=default21"), std::string::npos) << help.out;  // --stimuli
  for (const char* bad : {"0x10", "-1", "1e3", "12x", "\"\""}) {
    const CliRun r = run(std::string("--seed ") + bad + " --out " + temp("seed").string());
    EXPECT_EQ(r.code, 2) << bad;
    EXPECT_NE(r.err.find("is not a whole number"), std::string::npos) << r.err;
  }
  const CliRun typo = run("comapre --metric m.json M1 M2");
  EXPECT_EQ(typo.code, 2);
  EXPECT_NE(typo.err.find("unknown command 'comapre' (did you mean 'compare'?)"), std::string::npos) << typo.err;
  const CliRun opt = run("--seeed 3 --out " + temp("typo").string());
  EXPECT_EQ(opt.code, 2);
  EXPECT_NE(opt.err.find("unknown option '--seeed' (did you mean '--seed'?)"), std::string::npos) << opt.err;
  EXPECT_EQ(std::count(opt.err.begin(), opt.err.end(), '\n'), 1) << opt.err;
}

TEST(PlmFitCli, UnknownWalkerInMatrix) {
  nlohmann::json j = valid_matrix();
  j["walkers"][3] = "Z9";
  const fs::path p = temp("unknown.json");
  write(p, j.dump());
  expect_one_line_error(run("--stimuli default21 --matrix " + p.string() + " --out " + temp("o1").string()),
                        p.string(), "Z9");
}

TEST(PlmFitCli, NaNEntries) {
  const fs::path p = temp("nan.json");
  std::string text = valid_matrix().dump();
  text.replace(text.find("0.0,"), 3, "NaN");  // not JSON at all
  write(p, text);
  expect_one_line_error(run("--matrix " + p.string() + " --out " + temp("o2").string()), p.string(), "JSON");
  nlohmann::json j = valid_matrix();
  j["difference"][2][3] = "NaN";
  j["difference"][3][2] = "NaN";
  write(p, j.dump());
  expect_one_line_error(run("--matrix " + p.string() + " --out " + temp("o2").string()), p.string(),
                        "difference[2][3]");
}

TEST(PlmFitCli, WrongSizes) {
  nlohmann::json j = valid_matrix();
  j["difference"][4].erase(0);
  const fs::path p = temp("short.json");
  write(p, j.dump());
  expect_one_line_error(run("--matrix " + p.string() + " --out " + temp("o3").string()), p.string(),
                        "difference[4]");
  j = valid_matrix();
  j["difference"].erase(20);
  write(p, j.dump());
  expect_one_line_error(run("--matrix " + p.string() + " --out " + temp("o3").string()), p.string(), "rows");
}

TEST(PlmFitCli, AsymmetricAndOutOfRange) {
  nlohmann::json j = valid_matrix();
  j["difference"][1][2] = 0.9;
  j["difference"][2][1] = 0.1;
  const fs::path p = temp("asym.json");
  write(p, j.dump());
  expect_one_line_error(run("--matrix " + p.string() + " --out " + temp("o4").string()), p.string(), "symmetric");
  j = valid_matrix();
  j["difference"][1][2] = j["difference"][2][1] = 7.0;
  write(p, j.dump());
  expect_one_line_error(run("--matrix " + p.string() + " --out " + temp("o4").string()), p.string(), "[0, 1]");
}

TEST(PlmFitCli, MetricFileForAnotherSkeleton) {
  const fs::path p = temp("other.json");
  write(p, R"({"format":"plm-metric","version":1,"skeleton":["root","a","b"],"groups":{"x":["a","b"]},
              "c":0,"terms":[{"component":"angles","shaping":"squared","weights":{"x":1}}]})");
  expect_one_line_error(run("compare --metric " + p.string() + " M1 M2"), p.string(), "skeleton");
  write(p, R"({"format":"plm-metric","version":1,"skeleton":"mannequin","groups":{"x":["elbow"]},
              "c":0,"terms":[{"component":"angles","shaping":"squared","weights":{"x":1}}]})");
  expect_one_line_error(run("compare --metric " + p.string() + " M1 M2"), p.string(), "elbow");
  write(p, R"({"format":"plm-metric","version":1,"c":0,"terms":[{"component":"angles","shaping":"squared","weights":{"head":1}}]})");
  expect_one_line_error(run("compare --metric " + p.string() + " M1 M2"), p.string(), "missing weight");
}

TEST(PlmFitCli, FitsTheTableWritesFilesAndCompares) {
  const fs::path p = temp("good.json");
  write(p, valid_matrix().dump());
  const fs::path out = temp("fit");
  const CliRun r = run("--stimuli default21 --matrix " + p.string() + " --out " + out.string() +
                    " --starts 10 --samples 16 --bootstrap 5 --seed 4");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("angles-sigmoid"), std::string::npos);
  EXPECT_NE(r.out.find("left out 1 missing pairs"), std::string::npos) << r.out;
  EXPECT_TRUE(r.err.empty()) << "no progress bar when stderr is not a terminal: " << r.err;
  for (const char* f : {"table.md", "table.csv", "table.json", "report.html", "metrics/all-power.json"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  {
    // Every cell is bootstrapped, so every table can mark weights not identified.
    std::ifstream in(out / "table.json");
    const nlohmann::json j = nlohmann::json::parse(in);
    ASSERT_EQ(j["cells"].size(), 20u);
    for (const auto& c : j["cells"]) EXPECT_TRUE(c.contains("weight_intervals_95")) << c["cell"];
  }
  auto m = plm::Metric::load((out / "metrics/positions-manhattan.json").string());
  ASSERT_TRUE(m.ok()) << m.error().to_string();
  EXPECT_EQ(m->samples(), 16);
  const CliRun c = run("compare --metric " + (out / "metrics/positions-manhattan.json").string() + " M1 F2");
  EXPECT_EQ(c.code, 0) << c.err;
  EXPECT_NE(c.out.find("M1 F2"), std::string::npos);
  const CliRun unknown = run("compare --metric " + (out / "metrics/positions-manhattan.json").string() + " M1 Q7");
  EXPECT_EQ(unknown.code, 2);
  const CliRun maps = run("maps M1 F2 --out " + (out / "maps").string() + " --samples 16");
  EXPECT_EQ(maps.code, 0) << maps.err;
  EXPECT_TRUE(fs::exists(out / "maps" / "velocities-thigh.png"));
}

}  // namespace

namespace {

// compare on two BVH files baked on the fly: a take against itself is at the
// metric's constant (0 here), two different walkers are not; a broken or
// missing BVH file is one line naming it.
TEST(PlmFitCli, CompareBakesBvhFilesOnTheFly) {
  const std::string mocap = PLM_MOCAP_DIR;
  if (!fs::exists(mocap + "/cmu-mb/07_01.bvh")) GTEST_SKIP() << "shared mocap folder not found at " << mocap;
  const std::string metric = std::string(PLM_SOURCE_DIR) + "/tests/e2e/data/truth-angles-manhattan-metric.json";
  const std::string a = mocap + "/cmu-mb/07_01.bvh", b = mocap + "/cmu-mb/08_01.bvh";
  auto distance = [](const CliRun& r) { return std::stod(r.out.substr(r.out.rfind(' ', r.out.find(" (best") - 1) + 1)); };
  const CliRun same = run("compare --metric " + metric + " " + a + " " + a);
  ASSERT_EQ(same.code, 0) << same.err;
  EXPECT_EQ(same.out.rfind("07_01 07_01 ", 0), 0u) << same.out;
  EXPECT_NEAR(distance(same), 0.0, 1e-9);
  const CliRun other = run("compare --metric " + metric + " " + a + " " + b);
  ASSERT_EQ(other.code, 0) << other.err;
  EXPECT_GT(distance(other), 0.01) << other.out;
  // A walker of the set against a BVH file works too (both on the mannequin).
  EXPECT_EQ(run("compare --metric " + metric + " M1 " + a).code, 0);

  const fs::path broken = temp("broken.bvh");
  write(broken, "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0\n");
  expect_one_line_error(run("compare --metric " + metric + " " + broken.string() + " M1"), broken.string(), "line");
  expect_one_line_error(run("compare --metric " + metric + " M1 " + temp("missing.bvh").string()),
                        temp("missing.bvh").string(), "no such BVH file");
}

}  // namespace

namespace {

// A tidy trial CSV over default21: `n` trials of random quadruples, each
// answered with the pair of the two lowest ids (a made-up but consistent rule).
std::string trials_csv(int n) {
  std::vector<std::string> ids;
  for (int i = 1; i <= 14; ++i) ids.push_back("M" + std::to_string(i));
  for (int i = 1; i <= 7; ++i) ids.push_back("F" + std::to_string(i));
  std::string s = "session_uuid,participant,trial,attempt,outcome,top_left,top_right,bottom_left,bottom_right,"
                  "chosen_1,chosen_2,rt_ms,first_click_ms,dropped_frames,practice,session_status,input_method\n";
  unsigned x = 7;
  for (int t = 0; t < n; ++t) {
    int w[4];
    for (int k = 0; k < 4; ++k) {
      bool again;
      do {
        x = x * 1103515245u + 12345u;
        w[k] = static_cast<int>((x >> 16) % 21);
        again = false;
        for (int j = 0; j < k; ++j) again = again || w[j] == w[k];
      } while (again);
    }
    int lo[4] = {w[0], w[1], w[2], w[3]};
    std::sort(lo, lo + 4);
    s += "u1,P" + std::to_string(t % 5) + "," + std::to_string(t + 1) + ",1,answered";
    for (int k = 0; k < 4; ++k) s += "," + ids[w[k]];
    s += "," + ids[lo[0]] + "," + ids[lo[1]] + ",1200.0,700.0,0,0,completed,simulated\n";
  }
  return s;
}

TEST(PlmFitCli, ChoiceModelFromTrialsWritesBothMethodsSideBySide) {
  const fs::path csv = temp("trials.csv");
  write(csv, trials_csv(300));
  const fs::path out = temp("fit-choice");
  const CliRun r = run("--trials " + csv.string() + " --model both --cells angles-manhattan,positions-power --out " +
                       out.string() + " --starts 10 --choice-starts 10 --samples 16 --bootstrap 5 --no-cv");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("method: choice"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("method: difference"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("angles-sigmoid"), std::string::npos) << "--cells fits only the named cells";
  for (const char* f : {"table.json", "choice-table.json", "choice-table.csv", "report.html",
                        "metrics/angles-manhattan.json", "metrics/choice/angles-manhattan.json",
                        "metrics/choice/positions-power.json"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  std::ifstream in(out / "choice-table.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["model"], "choice");
  EXPECT_EQ(j["trials"], 300);
  EXPECT_EQ(j["participants"], 5);
  EXPECT_EQ(j["cells"].size(), 2u);
  EXPECT_TRUE(j["cells"][0].contains("nll"));
  EXPECT_TRUE(j["cells"][0].contains("standardised_weights"));
  // A fitted metric gives d(a, a) = 0, and compare prints it.
  const CliRun self = run("compare --metric " + (out / "metrics/choice/angles-manhattan.json").string() + " M3 M3");
  EXPECT_EQ(self.code, 0) << self.err;
  EXPECT_NE(self.out.find("M3 M3 0.000000"), std::string::npos) << self.out;
}

TEST(PlmFitCli, ChoiceModelBadArguments) {
  const fs::path csv = temp("trials-bad.csv");
  write(csv, trials_csv(3) + "u1,P1,9,1,answered,M1,M2,F1,F2,M1,F9,1,1,0,0,completed,mouse\n");
  CliRun r = run("--trials " + csv.string() + " --out " + temp("x").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find(csv.string() + ":line 5:"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  write(csv, trials_csv(20));
  r = run("--trials " + csv.string() + " --out " + temp("x").string() + " --cells angles-wobbly");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("angles-wobbly"), std::string::npos) << r.err;
  r = run("--matrix " + temp("none.json").string() + " --model choice --out " + temp("x").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--trials"), std::string::npos) << r.err;
  r = run("--trials " + csv.string() + " --lapse 1.5 --out " + temp("x").string());
  EXPECT_EQ(r.code, 2);
  r = run("--trials " + temp("missing.csv").string() + " --out " + temp("x").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("missing.csv"), std::string::npos) << r.err;
}

}  // namespace

namespace {

// A stimulus set whose label or name has the wrong JSON type used to abort with
// an uncaught nlohmann type_error (exit 134); it is bad input like any other.
TEST(PlmFitCli, StimulusSetWithWrongTypesIsRefusedWithOneLine) {
  auto set = plm::open_stimulus_set("default21");
  ASSERT_TRUE(set.ok());
  const fs::path good = temp("set.json");
  ASSERT_TRUE(plm::save_stimulus_set(*set, good.string()).ok());
  nlohmann::json j = nlohmann::json::parse(std::ifstream(good));
  struct Case { const char* what; std::function<void(nlohmann::json&)> edit; const char* key; };
  const std::vector<Case> cases = {
      {"label", [](nlohmann::json& x) { x["walkers"][0]["label"] = 7; }, "walkers[0].label"},
      {"name", [](nlohmann::json& x) { x["name"] = 3.5; }, "key name"},
      {"format", [](nlohmann::json& x) { x["format"] = 1; }, "key format"},
  };
  for (const Case& c : cases) {
    nlohmann::json bad = j;
    c.edit(bad);
    const fs::path p = temp(std::string("bad-") + c.what + ".json");
    write(p, bad.dump());
    const CliRun r = run("compare --stimuli " + p.string() + " --metric " + p.string() + " M1 M2");
    EXPECT_EQ(r.code, 2) << c.what << ": " << r.err;
    EXPECT_NE(r.err.find(p.string()), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(c.key), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
}

}  // namespace


namespace {

std::string read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Figures, the HTML table and provenance of a fit: every figure as SVG with its
// axis labels as text, PDF and PNG; the table is a sortable HTML table with
// flags and their legend; table.json and every metric file name the build,
// the command line and the inputs.
TEST(PlmFitCli, ReportHasFiguresHtmlTableAndProvenance) {
  const fs::path p = temp("prov-matrix.json");
  write(p, valid_matrix().dump());
  const fs::path out = temp("fit-prov");
  const CliRun r = run("--stimuli default21 --matrix " + p.string() + " --out " + out.string() +
                       " --cells angles-manhattan,positions-power --starts 5 --samples 16 --bootstrap 5 --seed 3");
  ASSERT_EQ(r.code, 0) << r.err;
  // The maps of the perceived most different pair sit in figures/maps/<a>-<b>/.
  fs::path pair;
  for (const auto& e : fs::directory_iterator(out / "figures/maps")) pair = fs::relative(e.path(), out);
  ASSERT_FALSE(pair.empty());
  for (const std::string& stem : {std::string("figures/scatter-angles-manhattan"), std::string("figures/weights-positions-power"),
                                 (pair / "positions").string(), (pair / "positions-thigh").string()})
    for (const char* ext : {".svg", ".pdf", ".png"}) EXPECT_TRUE(fs::exists(out / (stem + ext))) << stem << ext;
  const auto scatter = plm::testing::svg_texts((out / "figures/scatter-angles-manhattan.svg").string());
  ASSERT_TRUE(scatter.has_value());
  for (const char* t : {"model prediction of D", "perceived D = 1 - chosen/shown", "identity (perfect model)"})
    EXPECT_TRUE(plm::testing::contains(*scatter, t)) << t;
  const auto weights = plm::testing::svg_texts((out / "figures/weights-positions-power.svg").string());
  ASSERT_TRUE(weights.has_value());
  EXPECT_TRUE(plm::testing::contains(*weights, "weight group"));
  EXPECT_TRUE(plm::testing::contains(*weights, "weight (per m)"));
  const auto map = plm::testing::svg_texts((out / pair / "positions.svg").string());
  ASSERT_TRUE(map.has_value());
  EXPECT_TRUE(plm::testing::contains(*map, "summed position difference (m)"));
  const std::string a = pair.filename().string().substr(0, pair.filename().string().find('-'));
  EXPECT_TRUE(plm::testing::contains(*map, "phase sample of " + a + " (samples)")) << a;

  const std::string html = read_all(out / "report.html");
  for (const char* s : {"<table class=\"fit sortable\"", "<tr class=\"best\">", "class=\"flag", "Flags:",
                        "addEventListener('click'", "id=\"methods\"", "id=\"provenance\""})
    EXPECT_NE(html.find(s), std::string::npos) << s;
  EXPECT_EQ(html.find("<pre>"), std::string::npos);
  EXPECT_EQ(html.find("https://"), std::string::npos);

  const nlohmann::json table = nlohmann::json::parse(read_all(out / "table.json"));
  const auto metric = nlohmann::json::parse(read_all(out / "metrics/angles-manhattan.json"));
  for (const nlohmann::json& prov : {table["provenance"], metric["fit"]["provenance"]}) {
    ASSERT_TRUE(prov.is_object()) << prov.dump();
    EXPECT_EQ(prov["tool"], "plm-fit");
    EXPECT_FALSE(prov["git_revision"].get<std::string>().empty());
    EXPECT_NE(prov["command_line"].get<std::string>().find("--matrix " + p.string()), std::string::npos);
    ASSERT_EQ(prov["inputs"].size(), 1u);  // default21 is built in, not a file
    EXPECT_EQ(prov["inputs"][0]["path"], p.string());
    EXPECT_EQ(prov["seeds"]["seed"], 3);
  }
  EXPECT_TRUE(plm::Metric::load((out / "metrics/angles-manhattan.json").string()).ok());
}

}  // namespace
