// plm-experiment in a real window (Xvfb + Mesa in CI) with a simulated
// observer completes a short study, and its database passes the analysis.
#include <gtest/gtest.h>

#include <fstream>

#include "e2e_util.h"
#include "schema/session_db.h"

namespace plm::e2e {
namespace {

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
  ASSERT_RAN(run(q(tool("plm-analyze")) + " G1.sqlite --out results --include-simulated", dir));
  EXPECT_TRUE(fs::exists(dir / "results/matrix.json"));
}

// A recorded session re-rendered in a window: the replay answers with the
// recorded choices at the recorded times and must log the same trials.
TEST(GuiSmoke, WindowedReplayReproducesARecordedSession) {
  if (!std::getenv("DISPLAY")) GTEST_SKIP() << "no DISPLAY (run under xvfb-run)";
  ScratchDir scratch("gui-replay");
  const fs::path dir = scratch.path();
  ASSERT_RAN(run(q(tool("plm-experiment")) + " --participant R1 --db R1.sqlite --headless --config " +
                     q(kData + "/short-study.json") + " --simulate " +
                     q(kObservers + "/default21-style-observer.json") + " --seed 9",
                 dir));
  const auto r = run(q(tool("plm-experiment")) + " --db again.sqlite --replay R1.sqlite", dir);
  ASSERT_RAN(r);
  EXPECT_NE(r.out.find("replay matches R1.sqlite"), std::string::npos) << r.out;
  // It was drawn in a window, and holds the recorded answers.
  auto recorded = schema::SessionDb::open_read_only((dir / "R1.sqlite").string());
  auto replayed = schema::SessionDb::open_read_only((dir / "again.sqlite").string());
  ASSERT_TRUE(recorded && replayed);
  EXPECT_EQ(replayed->session()->mode, "replay");
  EXPECT_FALSE(replayed->session()->gl_renderer.empty());
  const auto a = *recorded->attempts(), b = *replayed->attempts();
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].chosen_1, b[i].chosen_1);
    EXPECT_EQ(a[i].chosen_2, b[i].chosen_2);
    if (a[i].second_click_s) {
      EXPECT_NEAR(*a[i].second_click_s, *b[i].second_click_s, 0.02);
    }
    EXPECT_GT(b[i].frames_drawn, 0);
  }
}

// A recording interrupted mid-trial (SIGINT) and resumed holds an aborted
// attempt; replayed in a window it becomes a pause through the pause overlay,
// and the replay must still log the same attempts.
TEST(GuiSmoke, WindowedReplayOfAnInterruptedSessionPausesWhereItStopped) {
  if (!std::getenv("DISPLAY")) GTEST_SKIP() << "no DISPLAY (run under xvfb-run)";
  ScratchDir scratch("gui-replay-pause");
  const fs::path dir = scratch.path();
  // Answers take 3 s and the fixation 0.3 s: once trial 1 is committed, trial 2
  // runs for the next 3.3 s, so a signal 1 s after the first committed attempt
  // lands mid-trial however long the start-up took on a loaded machine.
  {
    std::ofstream o(dir / "steady.json");
    o << R"({"truth": {"kind": "style"}, "noise_sd": 0.1, "lapse_rate": 0, "rt_log_mean": 1.0986,)"
      << R"( "rt_log_sd": 0.001, "timeout_rate": 0, "first_click_fraction": 0.5, "seed": 1})";
  }
  const std::string study = " --config " + q(kData + "/short-study.json") + " --simulate steady.json";
  const auto cut = run("( " + q(tool("plm-experiment")) + " --participant I1 --db I1.sqlite --headless --realtime --seed 3" +
                           study + " & pid=$!; for i in $(seq 600); do"
                           " n=$(sqlite3 -readonly I1.sqlite 'SELECT count(*) FROM attempt' 2>/dev/null || echo 0);"
                           " [ \"${n:-0}\" -ge 1 ] && break; sleep 0.05; done; sleep 1; kill -INT $pid; wait $pid )",
                       dir);
  ASSERT_EQ(cut.exit_code, 3) << cut.out << cut.err;  // aborted, resumable
  ASSERT_RAN(run(q(tool("plm-experiment")) + " --db I1.sqlite --headless --resume" + study, dir));
  auto recorded = schema::SessionDb::open_read_only((dir / "I1.sqlite").string());
  ASSERT_TRUE(recorded);
  int aborted = 0;
  const auto attempts = recorded->attempts();
  ASSERT_TRUE(attempts);
  for (const auto& a : *attempts) aborted += a.outcome == schema::Outcome::aborted;
  ASSERT_EQ(aborted, 1) << "the signal did not land in a trial";

  const auto r = run(q(tool("plm-experiment")) + " --db again.sqlite --replay I1.sqlite", dir);
  ASSERT_RAN(r);
  EXPECT_NE(r.out.find("replay matches I1.sqlite"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace plm::e2e
