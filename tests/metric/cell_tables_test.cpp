// metric/cell_tables.h: the outer searches (power n, sigmoid s) see the same
// tables whether the candidate phases' differences are kept in memory or
// computed again at every evaluation (too many pairs to keep).
#include "metric/cell_tables.h"

#include <gtest/gtest.h>

#include "metric/features.h"
#include "stimuli/procedural_walker.h"

namespace {

struct Search {
  std::vector<std::vector<double>> tables;  // every table the objective was given
  plm::FitCell cell;
};

// The search of one cell with an objective that records its tables: the
// spread of each pair's best uniform-weight distance (it moves with n and s).
Search run_search(const std::string& name, double max_kept_bytes) {
  auto set = plm::builtin_stimulus_set("default21");
  std::vector<plm::WalkerFeatures> f;
  for (int i = 0; i < 8; ++i) f.push_back(plm::compute_features(set->walkers[size_t(i) * 2], 24));
  std::vector<std::pair<int, int>> pairs;
  for (int a = 0; a < 8; ++a)
    for (int b = a + 1; b < 8; ++b) pairs.emplace_back(a, b);
  std::vector<plm::FitCell> cells = plm::select_cells({name});
  plm::CellTables ct(f, pairs, plm::mannequin_weight_groups(), cells, 2);
  ct.max_kept_bytes = max_kept_bytes;
  Search s;
  s.cell = cells[0];
  ct.search_shape(s.cell, cells, [&](const plm::PhaseGroupTable& T) {
    s.tables.push_back(T.values);
    double sum = 0, sum2 = 0;
    for (int p = 0; p < T.pairs; ++p) {
      double best = 1e300;
      for (int q = 0; q < T.phases; ++q) {
        double d = 0;
        for (int g = 0; g < T.groups; ++g) d += T.row(p, q)[g];
        best = std::min(best, d);
      }
      sum += best, sum2 += best * best;
    }
    const double mean = sum / T.pairs;
    return -(sum2 / T.pairs - mean * mean) / (mean * mean);  // the widest relative spread wins
  });
  return s;
}

TEST(CellTables, OuterSearchesSeeTheSameTablesKeptOrComputedAgain) {
  for (const std::string name : {"angles-power", "positions-sigmoid-s", "all-power"}) {
    const Search kept = run_search(name, 256e6), computed = run_search(name, 0.0);
    ASSERT_GE(kept.tables.size(), 19u) << name;  // 7 grid points and 12 golden steps
    EXPECT_EQ(kept.tables, computed.tables) << name;
    EXPECT_EQ(kept.cell.n, computed.cell.n) << name;
    EXPECT_EQ(kept.cell.scales, computed.cell.scales) << name;
    // Negative control: the tables do move with the parameter, so equal
    // sequences are not equal by being constant.
    EXPECT_NE(kept.tables.front(), kept.tables.back()) << name;
  }
}

}  // namespace
