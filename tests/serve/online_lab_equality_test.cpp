// The online study analyses as the lab's (issue 14): sessions answered
// through plm-serve, then the same answers replayed in the lab runner
// (plm-experiment --replay SESSION --headless, which re-runs each session on
// its recorded plan, seed and configuration and checks that it logs the same
// attempts); plm-analyze on the online folder and on the replayed folder must
// give the same matrix.json. A negative control shows that the comparison
// sees a changed answer set: without one session the matrices differ.
#include <gtest/gtest.h>

// Last: httplib.h (through the harness) must come after every Eigen header.
#include "serve_harness.h"

namespace {

using namespace serve_test;

std::string experiment_exe() { return bin_dir() + "/experiment/plm-experiment"; }

int run(const std::string& exe, const std::vector<std::string>& args, const std::string& log) {
  return proc::wait_exit(proc::spawn(exe, args, log + ".out", log + ".err"));
}

nlohmann::json matrix_of(const std::string& results) {
  return nlohmann::json::parse(read_file(results + "/matrix.json"), nullptr, false);
}

// matrix.json without what names the inputs (session uuids, provenance), which differ by design.
nlohmann::json analysed_content(nlohmann::json m) {
  m.erase("sessions");
  m.erase("provenance");
  return m;
}

TEST(OnlineLabEquality, PlmAnalyzeGivesTheSameMatrixOnlineAndReplayedInTheLabRunner) {
  const std::string dir = temp_dir("online-lab");
  ServerProcess server(dir, {"--stimuli", "default21", "--config", write_study(dir), "--db", dir + "/sessions"});
  ASSERT_TRUE(server.start()) << server.stderr_text();
  constexpr int kParticipants = 6;
  std::vector<std::string> ids;
  for (int i = 0; i < kParticipants; ++i) {
    ids.push_back("EQ" + std::to_string(i));
    SimulatedParticipant p(ids.back(), style_observer(500 + i), server.port());
    ASSERT_TRUE(p.run()) << p.end_screen().dump();
    ASSERT_EQ(p.end_screen()["status"], "completed");
  }
  ASSERT_EQ(server.kill_now(SIGTERM), 0);

  // The lab runner replays each online session into a lab database of its own.
  fs::create_directories(dir + "/replayed");
  for (const auto& id : ids) {
    const std::string log = dir + "/replay-" + id;
    ASSERT_EQ(run(experiment_exe(),
                  {"--db", dir + "/replayed/" + id + ".sqlite", "--replay", dir + "/sessions/" + id + ".sqlite",
                   "--headless"},
                  log),
              0)
        << read_file(log + ".err");
    EXPECT_NE(read_file(log + ".out").find("replay matches"), std::string::npos) << read_file(log + ".out");
  }

  ASSERT_EQ(run(analyze_exe(), {dir + "/sessions", "--out", dir + "/online"}, dir + "/analyze-online"), 0)
      << read_file(dir + "/analyze-online.err");
  ASSERT_EQ(run(analyze_exe(), {dir + "/replayed", "--out", dir + "/lab"}, dir + "/analyze-lab"), 0)
      << read_file(dir + "/analyze-lab.err");
  const nlohmann::json online = matrix_of(dir + "/online"), lab = matrix_of(dir + "/lab");
  ASSERT_TRUE(online.is_object() && lab.is_object());
  EXPECT_EQ(online["sessions"].size(), size_t(kParticipants));
  EXPECT_EQ(lab["sessions"].size(), size_t(kParticipants));
  // Different sessions (the replays have their own uuids), the same analysis.
  EXPECT_NE(online["sessions"], lab["sessions"]);
  EXPECT_EQ(analysed_content(online), analysed_content(lab));
  EXPECT_EQ(online["difference"], lab["difference"]);
  // The difference matrix has data (not two empty matrices compared).
  double total = 0;
  for (const auto& row : online["shown"])
    for (const auto& v : row) total += v.get<double>();
  EXPECT_GT(total, 0);

  // Negative control: one replayed session fewer changes the matrix.
  fs::remove(dir + "/replayed/" + ids.back() + ".sqlite");
  ASSERT_EQ(run(analyze_exe(), {dir + "/replayed", "--out", dir + "/lab-fewer"}, dir + "/analyze-fewer"), 0)
      << read_file(dir + "/analyze-fewer.err");
  EXPECT_NE(analysed_content(matrix_of(dir + "/lab-fewer"))["shown"], analysed_content(online)["shown"]);
  fs::remove_all(dir);
}

}  // namespace
