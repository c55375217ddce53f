// Unit tests of plm-serve's checks at the edge: static paths, attempt
// reports, listen addresses, secrets, participant ids.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "experiment/study_config.h"
#include "serve/attempt_report.h"
#include "serve/online_config.h"
#include "serve/secret.h"
#include "serve/serve_app.h"
#include "serve/session_store.h"
#include "serve/static_files.h"

namespace {

using plm::serve::parse_attempt_report;
using plm::serve::resolve_static;

const std::string kWeb = std::string(PLM_SOURCE_DIR) + "/web";

TEST(StaticFiles, ServesTheClientAndNothingElse) {
  ASSERT_TRUE(resolve_static(kWeb, "/"));
  EXPECT_NE(resolve_static(kWeb, "/")->path.find("index.html"), std::string::npos);
  ASSERT_TRUE(resolve_static(kWeb, "/app.js"));
  EXPECT_EQ(resolve_static(kWeb, "/app.js")->content_type, "text/javascript; charset=utf-8");
  for (const char* p : {"/../CMakeLists.txt", "/..", "/./app.js", "//etc/passwd", "/.hidden", "/a/../app.js",
                        "/app.js/", "/nope.js", "/%2e%2e/CMakeLists.txt", "/..%2fCMakeLists.txt", "", "app.js",
                        "/app.js\\..", "/web/../../CMakeLists.txt"})
    EXPECT_FALSE(resolve_static(kWeb, p)) << p;
}

TEST(StaticFiles, RefusesSymbolicLinksOutOfTheFolder) {
  namespace fs = std::filesystem;
  const fs::path d = fs::temp_directory_path() / ("plm-serve-static-" + std::to_string(getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  std::ofstream(d / "index.html") << "<p>hi</p>";
  fs::create_symlink(std::string(PLM_SOURCE_DIR) + "/README.md", d / "leak.txt");
  EXPECT_TRUE(resolve_static(d.string(), "/index.html"));
  EXPECT_FALSE(resolve_static(d.string(), "/leak.txt"));
  fs::remove_all(d);
}

nlohmann::json good_report() {
  return {{"attempt_id", "abcdefgh-1"}, {"trial", 1}, {"attempt", 1}, {"slot", 0}, {"onset_ms", 100.0},
          {"clicks", {{{"position", 0}, {"t_ms", 900.0}}, {{"position", 3}, {"t_ms", 1500.0}}}}};
}

TEST(AttemptReport, AcceptsAnAnswerAndATimeout) {
  auto r = parse_attempt_report(good_report());
  ASSERT_TRUE(r) << r.error().to_string();
  EXPECT_EQ(r->clicks.size(), 2u);
  nlohmann::json t = good_report();
  t["clicks"] = nlohmann::json::array();
  t["timeout"] = true;
  EXPECT_TRUE(parse_attempt_report(t));
  // Select, deselect, select two: an answer.
  nlohmann::json d = good_report();
  d["clicks"] = {{{"position", 1}, {"t_ms", 200.0}}, {{"position", 1}, {"t_ms", 300.0}},
                 {{"position", 2}, {"t_ms", 400.0}}, {{"position", 0}, {"t_ms", 500.0}}};
  EXPECT_TRUE(parse_attempt_report(d));
}

TEST(AttemptReport, RefusesWrongTypesAndImpossibleTrials) {
  std::vector<std::pair<std::string, nlohmann::json>> bad;
  auto with = [&](const std::string& why, const std::function<void(nlohmann::json&)>& f) {
    nlohmann::json j = good_report();
    f(j);
    bad.emplace_back(why, j);
  };
  with("trial as string", [](auto& j) { j["trial"] = "1"; });
  with("trial fractional", [](auto& j) { j["trial"] = 1.5; });
  with("position out of range", [](auto& j) { j["clicks"][0]["position"] = 4; });
  with("position negative", [](auto& j) { j["clicks"][0]["position"] = -1; });
  with("click not an object", [](auto& j) { j["clicks"][0] = 2; });
  with("clicks not an array", [](auto& j) { j["clicks"] = "0,3"; });
  with("unknown key", [](auto& j) { j["chosen"] = {"M1", "M2"}; });
  with("missing attempt id", [](auto& j) { j.erase("attempt_id"); });
  with("short attempt id", [](auto& j) { j["attempt_id"] = "a"; });
  with("attempt id with quote", [](auto& j) { j["attempt_id"] = "abc'; DROP TABLE attempt;--"; });
  with("NaN-like time", [](auto& j) { j["onset_ms"] = "NaN"; });
  with("click before onset", [](auto& j) { j["clicks"][0]["t_ms"] = 50.0; });
  with("one click, no timeout", [](auto& j) { j["clicks"].erase(1); });
  with("answer and timeout", [](auto& j) { j["timeout"] = true; });
  with("clicks after the answer", [](auto& j) { j["clicks"].push_back({{"position", 1}, {"t_ms", 1600.0}}); });
  with("frames backwards", [](auto& j) { j["frames_ms"] = {120.0, 110.0}; });
  with("body an array", [](auto& j) { j = nlohmann::json::array({1, 2}); });
  with("timeout as string", [](auto& j) { j["timeout"] = "yes"; });
  for (const auto& [why, j] : bad) EXPECT_FALSE(parse_attempt_report(j)) << why;
}

TEST(ListenAddress, LoopbackByDefaultAndStrictSyntax) {
  EXPECT_EQ(plm::serve::ServeOptions{}.listen, "127.0.0.1:8080");
  plm::serve::ListenAddress a;
  EXPECT_TRUE(plm::serve::parse_listen("127.0.0.1:0", a));
  EXPECT_EQ(a.host, "127.0.0.1");
  EXPECT_TRUE(plm::serve::parse_listen("[::1]:8080", a));
  EXPECT_EQ(a.host, "::1");
  for (const char* s : {"", "8080", ":8080", "127.0.0.1:", "127.0.0.1:65536", "127.0.0.1:-1", "host name:80",
                        "127.0.0.1:80x", "[::1:80"})
    EXPECT_FALSE(plm::serve::parse_listen(s, a)) << s;
}

TEST(Secrets, TokensAreRandomAndComparedWhole) {
  const std::string a = plm::serve::random_token(), b = plm::serve::random_token();
  EXPECT_NE(a, b);
  EXPECT_TRUE(plm::serve::is_session_token(a));
  EXPECT_FALSE(plm::serve::is_session_token(a.substr(1)));
  EXPECT_TRUE(plm::serve::constant_time_equal(a, a));
  EXPECT_FALSE(plm::serve::constant_time_equal(a, b));
  EXPECT_FALSE(plm::serve::constant_time_equal(a, a + "x"));
  EXPECT_FALSE(plm::serve::constant_time_equal(a, ""));
}

TEST(ParticipantIds, OnlyFileSafeIds) {
  EXPECT_TRUE(plm::serve::is_participant_id("5f3c2a1b9e8d7c6b5a4f3e2d"));
  EXPECT_TRUE(plm::serve::is_participant_id("P_01-a"));
  for (const char* s : {"", "../x", "a/b", "a b", "x'--", "<script>", ".hidden", "ä"})
    EXPECT_FALSE(plm::serve::is_participant_id(s)) << s;
  EXPECT_FALSE(plm::serve::is_participant_id(std::string(65, 'a')));
}

// The client builds every text with textContent: no string becomes markup.
TEST(WebClient, NeverInterpretsTextAsHtml) {
  for (const char* f : {"app.js", "render.js", "index.html"}) {
    std::ifstream in(kWeb + "/" + f);
    ASSERT_TRUE(in) << f;
    std::string s((std::istreambuf_iterator<char>(in)), {});
    for (const char* sink : {"innerHTML", "outerHTML", "insertAdjacentHTML", "document.write", "eval(", "new Function"})
      EXPECT_EQ(s.find(sink), std::string::npos) << f << " uses " << sink;
    EXPECT_EQ(s.find("http://"), std::string::npos) << f << " loads something from elsewhere";
    EXPECT_EQ(s.find("https://"), std::string::npos) << f << " loads something from elsewhere";
  }
}

}  // namespace

namespace {

std::string write_temp(const std::string& name, const std::string& text) {
  const std::string p = (std::filesystem::temp_directory_path() /
                         ("plm-serve-config-" + std::to_string(getpid()) + "-" + name)).string();
  std::ofstream(p) << text;
  return p;
}

// One study file for lab and browser: plm-experiment's reader accepts the
// `online` object, plm-serve's reads it strictly.
TEST(OnlineConfig, OneStudyFileForLabAndBrowser) {
  const std::string p = write_temp("ok.json",
                                   "{\"trials\": 12, \"online\": {\"participant_param\": \"PID\", "
                                   "\"completion_code\": \"XYZ\", \"consent\": \"# Consent\"}}");
  auto lab = plm::experiment::load_study_config(p);
  ASSERT_TRUE(lab) << lab.error().to_string();
  EXPECT_EQ(lab->trials, 12);
  auto online = plm::serve::load_online_config(p);
  ASSERT_TRUE(online) << online.error().to_string();
  EXPECT_EQ(online->participant_param, "PID");
  EXPECT_EQ(online->study_param, "STUDY_ID");
  EXPECT_EQ(online->completion_code, "XYZ");
  std::filesystem::remove(p);
}

TEST(OnlineConfig, MistakesNameTheKey) {
  for (auto [text, key] : std::vector<std::pair<std::string, std::string>>{
           {"{\"online\": {\"consentt\": \"x\"}}", "online.consentt"},
           {"{\"online\": {\"completion_url\": \"javascript:alert(1)\"}}", "online.completion_url"},
           {"{\"online\": {\"participant_param\": \"a b\"}}", "online.participant_param"},
           {"{\"online\": {\"min_screen_width_px\": -1}}", "online.min_screen_width_px"},
           {"{\"online\": 5}", "online"}}) {
    const std::string p = write_temp("bad.json", text);
    auto c = plm::serve::load_online_config(p);
    ASSERT_FALSE(c) << text;
    EXPECT_NE(c.error().to_string().find(key), std::string::npos) << c.error().to_string();
    std::filesystem::remove(p);
  }
}

}  // namespace
