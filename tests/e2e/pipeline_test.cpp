// The whole study on a small scale, through the real executables and files:
// bake -> simulated sessions -> analyse -> export -> fit -> load the metrics.
#include <gtest/gtest.h>

#include "e2e_util.h"
#include "metric/metric.h"
#include "stimuli/stimulus_set.h"

namespace plm::e2e {
namespace {

const std::string kObservers = std::string(PLM_SOURCE_DIR) + "/experiment/observers";

// Runs `participants` headless simulated sessions, one database each.
void run_sessions(const fs::path& dir, const std::string& set, const std::string& observer, int participants,
                  int seed0) {
  for (int p = 1; p <= participants; ++p) {
    const std::string id = "P" + std::to_string(p);
    const RunResult r = run(q(tool("plm-experiment")) + " --stimuli " + q(set) + " --participant " + id +
                                " --db " + id + ".sqlite --headless --simulate " + q(observer) +
                                " --seed " + std::to_string(seed0 + p),
                            dir);
    ASSERT_RAN(r);
  }
}

std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream s(line);
  std::string cell;
  while (std::getline(s, cell, ',')) cells.push_back(cell);
  if (!line.empty() && line.back() == ',') cells.push_back("");
  return cells;
}

TEST(Pipeline, SmallStudyThroughTheRealExecutables) {
  ScratchDir scratch("pipeline");
  const fs::path dir = scratch.path();

  ASSERT_RAN(run(q(tool("plm-stimuli")) + " builtin default21 --out set.json", dir));
  auto set = load_stimulus_set((dir / "set.json").string());
  ASSERT_TRUE(set.ok()) << set.error().to_string();
  ASSERT_EQ(set->walkers.size(), 21u);

  run_sessions(dir, "set.json", kObservers + "/default21-style-observer.json", 6, 100);

  ASSERT_RAN(run(q(tool("plm-analyze")) + " P1.sqlite P2.sqlite P3.sqlite P4.sqlite P5.sqlite P6.sqlite --out results --include-simulated", dir));

  // matrix.json: DESIGN's keys, square matrices over the set's walkers.
  const auto m = read_json(dir / "results/matrix.json");
  for (const char* key : {"walkers", "labels", "difference", "shown", "chosen", "triangle_inequality", "pca", "kmeans", "sessions"})
    EXPECT_TRUE(m.contains(key)) << "matrix.json lacks " << key;
  for (const char* key : {"satisfied", "total", "fraction"}) EXPECT_TRUE(m["triangle_inequality"].contains(key)) << key;
  for (const char* key : {"order", "scores", "explained_variance"}) EXPECT_TRUE(m["pca"].contains(key)) << key;
  for (const char* key : {"labels", "membership", "seed"}) EXPECT_TRUE(m["kmeans"].contains(key)) << key;
  ASSERT_EQ(m["walkers"].size(), 21u);
  ASSERT_EQ(m["difference"].size(), 21u);
  EXPECT_EQ(m["sessions"].size(), 6u);
  EXPECT_EQ(m["labels"]["M1"], "male");
  EXPECT_EQ(m["labels"]["F1"], "female");
  // D(a,a) = 0, symmetric, in [0,1] where present.
  for (size_t a = 0; a < 21; ++a) {
    EXPECT_EQ(m["difference"][a][a].get<double>(), 0.0);
    for (size_t b = 0; b < 21; ++b) {
      const auto& v = m["difference"][a][b];
      if (v.is_null()) { EXPECT_TRUE(m["difference"][b][a].is_null()); continue; }
      EXPECT_GE(v.get<double>(), 0.0);
      EXPECT_LE(v.get<double>(), 1.0);
      EXPECT_DOUBLE_EQ(v.get<double>(), m["difference"][b][a].get<double>());
    }
  }
  // Each session answers 63 trials, each showing 6 pairs: shown sums to 6*63*6*2.
  double shown_total = 0;
  for (const auto& row : m["shown"]) for (const auto& v : row) shown_total += v.get<double>();
  EXPECT_EQ(shown_total, 6.0 * 63 * 6 * 2);
  for (const char* f : {"difference.csv", "shown.csv", "chosen.csv", "summary.json", "report.html"})
    EXPECT_TRUE(fs::exists(dir / "results" / f)) << f;

  // Tidy export: the contract's columns, in order; one row per attempt.
  ASSERT_RAN(run(q(tool("plm-analyze")) + " export P1.sqlite P2.sqlite --csv trials.csv", dir));
  std::ifstream csv(dir / "trials.csv");
  std::string header;
  std::getline(csv, header);
  const std::vector<std::string> want = {"session_uuid", "participant", "trial", "attempt", "outcome",
                                         "top_left", "top_right", "bottom_left", "bottom_right",
                                         "chosen_1", "chosen_2", "rt_ms", "first_click_ms", "dropped_frames"};
  const auto cols = split_csv_line(header);
  ASSERT_GE(cols.size(), want.size());
  for (size_t i = 0; i < want.size(); ++i) EXPECT_EQ(cols[i], want[i]) << "column " << i;
  int answered = 0, rows = 0;
  for (std::string line; std::getline(csv, line);) {
    ++rows;
    const auto cells = split_csv_line(line);
    ASSERT_GE(cells.size(), want.size()) << line;
    if (cells[4] == "answered") {
      ++answered;
      EXPECT_FALSE(cells[9].empty());
      EXPECT_GT(std::stod(cells[11]), std::stod(cells[12]));  // second click after the first
    } else if (cells[4] == "timeout") {
      EXPECT_TRUE(cells[9].empty() && cells[10].empty() && cells[11].empty()) << line;
    }
  }
  EXPECT_EQ(answered, 2 * 63);
  EXPECT_GE(rows, answered);

  // Fit (few starts: this checks the contract, not the optimum) and load every metric file.
  ASSERT_RAN(run(q(tool("plm-fit")) + " --stimuli set.json --matrix results/matrix.json --out fit --starts 20 --bootstrap 20", dir));
  int metrics = 0;
  for (const auto& e : fs::directory_iterator(dir / "fit/metrics")) {
    auto metric = Metric::load(e.path().string());
    ASSERT_TRUE(metric.ok()) << metric.error().to_string();
    const double d = metric->clip_distance(*set->find("M1"), *set->find("F1"));
    EXPECT_TRUE(std::isfinite(d)) << e.path();
    ++metrics;
  }
  EXPECT_GE(metrics, 16);
  EXPECT_TRUE(fs::exists(dir / "fit/report.html"));
  EXPECT_TRUE(fs::exists(dir / "fit/table.csv"));
}

}  // namespace
}  // namespace plm::e2e
