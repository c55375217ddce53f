// plm-serve's page in a real browser: headless Chromium loads it, and a
// participant's clicks (DevTools protocol: Input.dispatchMouseEvent on the
// rendered quadrants) answer a short study to its end screen. The database
// holds exactly the clicked pairs. Screenshots of a trial and of the fixation
// screen are kept in the build folder (tests/serve/browser-shots/).
#include <gtest/gtest.h>

#include "schema/session_db.h"
// Last: httplib.h (through the harness) must come after every Eigen header.
#include "serve_harness.h"

namespace {

using namespace serve_test;

TEST(ServeBrowser, ChromiumClicksThroughAStudyAndTheDatabaseHoldsTheClickedPairs) {
  std::string chromium;
  for (const char* p : {"/usr/bin/chromium", "/usr/bin/chromium-browser", "/usr/bin/google-chrome"})
    if (chromium.empty() && fs::exists(p)) chromium = p;
  if (chromium.empty()) GTEST_SKIP() << "chromium not installed; the page is not checked in a browser";
  const std::string dir = temp_dir("browser");
  const std::string study = dir + "/study.json";
  write_file(study, "{\"trials\": 4, \"fixation_s\": 0.5, \"online\": {\"completion_code\": \"C0MPL3TE\"}}");
  ServerProcess server(dir, {"--config", study, "--db", dir + "/sessions"});
  ASSERT_TRUE(server.start()) << server.stderr_text();
  const std::string shots = bin_dir() + "/tests/serve/browser-shots";
  fs::create_directories(shots);
  const std::string url = "http://127.0.0.1:" + std::to_string(server.port()) +
                          "/?PROLIFIC_PID=B01&STUDY_ID=STUDY&SESSION_ID=S1";
  const pid_t pid = proc::spawn(PLM_PYTHON3, {std::string(PLM_SOURCE_DIR) + "/tests/serve/browser_driver.py", chromium,
                                              url, shots, "10"},
                                dir + "/driver.out", dir + "/driver.err");
  ASSERT_EQ(proc::wait_exit(pid), 0) << read_file(dir + "/driver.out") << read_file(dir + "/driver.err");
  const nlohmann::json r = nlohmann::json::parse(read_file(dir + "/driver.out"));
  ASSERT_EQ(r["trials"], 4) << r.dump();
  EXPECT_NE(r["end"].get<std::string>().find("C0MPL3TE"), std::string::npos) << r.dump();
  auto d = plm::schema::SessionDb::open_read_only(dir + "/sessions/B01.sqlite");
  ASSERT_TRUE(d) << d.error().to_string();
  EXPECT_EQ(d->session()->status, plm::schema::SessionStatus::completed);
  const auto rec = *d->attempts();
  ASSERT_EQ(rec.size(), 4u);
  for (size_t i = 0; i < rec.size(); ++i) {
    const int a = r["clicked"][i][0], b = r["clicked"][i][1];
    EXPECT_EQ(rec[i].outcome, plm::schema::Outcome::answered);
    EXPECT_EQ(rec[i].chosen_1, rec[i].walkers[size_t(a)]) << "trial " << i + 1;
    EXPECT_EQ(rec[i].chosen_2, rec[i].walkers[size_t(b)]) << "trial " << i + 1;
    EXPECT_EQ(rec[i].input_method, "mouse");
    // The response time is the page's own: the two clicks came about 0.1 s apart.
    EXPECT_GT(*rec[i].second_click_s - *rec[i].first_click_s, 0.05);
    EXPECT_GE(rec[i].frames_drawn, 2);  // onset and later frames (software GL in headless Chromium is slow)
  }
  // Screenshots: a trial has the four wooden figures (much more detail than a grey screen).
  EXPECT_GT(fs::file_size(shots + "/trial.png"), 4 * fs::file_size(shots + "/fixation.png"));
  server.kill_now(SIGTERM);
  fs::remove_all(dir);
}

}  // namespace
