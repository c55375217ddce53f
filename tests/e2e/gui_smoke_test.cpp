// plm-experiment in a real window (Xvfb + Mesa in CI) with a simulated
// observer completes a short study, and its database passes the analysis.
#include <gtest/gtest.h>

#include "e2e_util.h"

namespace plm::e2e {
namespace {

const std::string kData = std::string(PLM_SOURCE_DIR) + "/tests/e2e/data";
const std::string kObservers = std::string(PLM_SOURCE_DIR) + "/experiment/observers";

TEST(GuiSmoke, WindowedSimulatedSessionCompletesAndAnalyses) {
  if (!std::getenv("DISPLAY")) GTEST_SKIP() << "no DISPLAY (run under xvfb-run)";
  ScratchDir scratch("gui-smoke");
  const fs::path dir = scratch.path();
  ASSERT_RAN(run(q(tool("plm-experiment")) + " --participant G1 --db G1.sqlite --config " +
                     q(kData + "/short-study.json") + " --simulate " +
                     q(kObservers + "/default21-style-low-noise-observer.json") + " --seed 5",
                 dir));
  ASSERT_RAN(run(q(tool("plm-analyze")) + " export G1.sqlite --csv g1.csv", dir));
  const std::string csv = read_file(dir / "g1.csv");
  int answered = 0;
  for (size_t p = csv.find(",answered,"); p != std::string::npos; p = csv.find(",answered,", p + 1)) ++answered;
  EXPECT_EQ(answered, 4);
  // The windowed session logs real frames.
  EXPECT_NE(csv.find("simulated"), std::string::npos);
  ASSERT_RAN(run(q(tool("plm-analyze")) + " G1.sqlite --out results", dir));
  EXPECT_TRUE(fs::exists(dir / "results/matrix.json"));
}

}  // namespace
}  // namespace plm::e2e
