// The admin page in a real browser: headless Chromium loads /admin.html, the
// token is typed into it (DevTools Input.insertText), a wrong one is refused,
// the right one shows the live progress and the session list, and the
// Download button saves a consistent copy of a session database. The token
// is in no URL the page fetched and in none of the page's storage.
// Label `browser` (not under the sanitizers); skips without chromium.
#include <gtest/gtest.h>

// Last: httplib.h (through the harness) must come after every Eigen header.
#include "serve_harness.h"

namespace {

using namespace serve_test;

const std::string kAdmin = "admin-page-token-0123456789abcdef";

std::string find_chromium() {
  for (const char* p : {"/usr/bin/chromium", "/usr/bin/chromium-browser", "/usr/bin/google-chrome"})
    if (fs::exists(p)) return p;
  return "";
}

TEST(ServeAdminPage, ChromiumShowsTheProgressAndDownloadsASessionWithTheTypedToken) {
  const std::string chromium = find_chromium();
  if (chromium.empty()) GTEST_SKIP() << "chromium not installed; the admin page is not checked in a browser";
  const std::string dir = temp_dir("admin-page");
  write_file(dir + "/admin.token", kAdmin + "\n");
  ServerProcess server(dir, {"--config", write_study(dir, 5), "--db", dir + "/sessions", "--admin-token-file",
                             dir + "/admin.token"});
  ASSERT_TRUE(server.start()) << server.stderr_text();
  SimulatedParticipant done("A1", style_observer(21), server.port());
  ASSERT_TRUE(done.run());
  SimulatedParticipant running("A2", style_observer(22), server.port());
  ASSERT_TRUE(running.run(2));

  const std::string url = "http://127.0.0.1:" + std::to_string(server.port()) + "/admin.html";
  const std::string driver = std::string(PLM_SOURCE_DIR) + "/tests/serve/admin_page_driver.py";
  const int rc = proc::wait_exit(
      proc::spawn(PLM_PYTHON3, {driver, chromium, url, dir, kAdmin}, dir + "/driver.out", dir + "/driver.err"));
  const nlohmann::json r = nlohmann::json::parse(read_file(dir + "/driver.out"), nullptr, false);
  ASSERT_EQ(rc, 0) << read_file(dir + "/driver.out") << read_file(dir + "/driver.err");
  ASSERT_FALSE(r.is_discarded()) << read_file(dir + "/driver.out");

  EXPECT_EQ(r["wrong_token_message"], "Wrong admin token.");
  EXPECT_EQ(r["progress"]["p-started"], "2");
  EXPECT_EQ(r["progress"]["p-running"], "1");
  EXPECT_EQ(r["progress"]["p-completed"], "1");
  EXPECT_EQ(r["progress"]["p-answered"], std::to_string(5 + answered_trials(recorded_attempts(dir + "/sessions/A2.sqlite"))));
  ASSERT_EQ(r["rows"].size(), 2u);
  int a1_timeouts = 0;
  for (const auto& a : recorded_attempts(dir + "/sessions/A1.sqlite"))
    a1_timeouts += !a.practice && a.outcome == plm::schema::Outcome::timeout;
  EXPECT_EQ(r["rows"][0], (nlohmann::json{"A1", "completed", "5", std::to_string(a1_timeouts), "yes"}));
  EXPECT_EQ(r["rows"][1][0], "A2");
  EXPECT_EQ(r["rows"][1][1], "running");
  // The download is A1's session, whole.
  const auto rec = recorded_attempts(r["download"].get<std::string>());
  EXPECT_EQ(answered_trials(rec), 5);
  EXPECT_EQ(unrecorded(done.acknowledged(), rec), 0);
  // The token went only in headers: in no URL, nothing stored in the page.
  ASSERT_GE(r["urls"].size(), 3u);
  for (const auto& u : r["urls"]) EXPECT_EQ(u.get<std::string>().find(kAdmin), std::string::npos) << u;
  EXPECT_EQ(r["storage"]["local"], 0);
  EXPECT_EQ(r["storage"]["session"], 0);
  EXPECT_EQ(r["storage"]["cookie"], "");
  server.kill_now(SIGTERM);
  EXPECT_EQ(server.stdout_text().find(kAdmin), std::string::npos);
  EXPECT_EQ(server.stderr_text().find(kAdmin), std::string::npos);
  fs::remove_all(dir);
}

}  // namespace
