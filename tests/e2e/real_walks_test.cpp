// The pipeline on real walks: the project's manifest of the shared mocap's
// straight walks is baked, simulated participants run on it, and it is
// analysed and fitted. Skipped where the shared folder is absent.
#include <gtest/gtest.h>

#include "e2e_util.h"
#include "stimuli/stimulus_set.h"

namespace plm::e2e {
namespace {


TEST(RealWalks, BakeRunAnalyseFit) {
  if (!fs::exists(std::string(PLM_MOCAP_DIR) + "/MANIFEST.csv"))
    GTEST_SKIP() << "shared mocap folder not found at " << PLM_MOCAP_DIR << "; real-walk pipeline skipped";
  ScratchDir scratch("real-walks");
  const fs::path dir = scratch.path();
  const std::string manifest = std::string(PLM_SOURCE_DIR) + "/stimuli/manifests/shared-walks.json";
  ASSERT_RAN(run(q(tool("plm-stimuli")) + " bake --manifest " + q(manifest) + " --out real.json", dir));
  auto set = load_stimulus_set((dir / "real.json").string());
  ASSERT_TRUE(set.ok()) << set.error().to_string();
  ASSERT_GE(set->walkers.size(), 12u);
  for (const Walker& w : set->walkers) {
    EXPECT_GE(w.period, 0.8) << w.id;
    EXPECT_LE(w.period, 1.6) << w.id;
    EXPECT_LE(w.seam_error, 2.0) << w.id;
  }

  // The truth metric works on any set on the mannequin.
  for (int p = 1; p <= 8; ++p) {
    const std::string id = "R" + std::to_string(p);
    ASSERT_RAN(run(q(tool("plm-experiment")) + " --stimuli real.json --participant " + id + " --db " + id +
                       ".sqlite --headless --simulate " + q(kData + "/truth-metric-observer.json") +
                       " --seed " + std::to_string(p),
                   dir));
  }
  ASSERT_RAN(run(q(tool("plm-analyze")) + " . --out results --include-simulated", dir));
  const auto m = read_json(dir / "results/matrix.json");
  EXPECT_EQ(m["walkers"].size(), set->walkers.size());
  EXPECT_EQ(m["sessions"].size(), 8u);

  ASSERT_RAN(run(q(tool("plm-fit")) + " --stimuli real.json --matrix results/matrix.json --out fit --starts 20 --bootstrap 10 --no-cv", dir));
  const auto table = read_json(dir / "fit/table.json");
  EXPECT_FALSE(table.empty());
  EXPECT_TRUE(fs::exists(dir / "fit/metrics/angles-manhattan.json"));
}

}  // namespace
}  // namespace plm::e2e
