// plm-serve against hostile requests and bad command lines: every request
// that is not the API's is answered 4xx and stores nothing; secrets stay
// secret; bad input on the command line is one line and exit 2.
#include <gtest/gtest.h>

#include "schema/session_db.h"
// Last: httplib.h (through the harness) must come after every Eigen header.
#include "serve_harness.h"

namespace {

using namespace serve_test;

const std::string kAdminToken = "adm1n-t0ken-which-is-long-enough";

int sqlite_files(const std::string& dir) {
  int n = 0;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) n += e.path().extension() == ".sqlite";
  return n;
}

class ServeSecurity : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = temp_dir(::testing::UnitTest::GetInstance()->current_test_info()->name());
    write_file(dir_ + "/admin.token", kAdminToken + "\n");
    server_ = std::make_unique<ServerProcess>(
        dir_, std::vector<std::string>{"--config", write_study(dir_, 3), "--db", dir_ + "/sessions",
                                       "--admin-token-file", dir_ + "/admin.token"});
    ASSERT_TRUE(server_->start()) << server_->stderr_text();
    port_ = server_->port();
  }
  void TearDown() override {
    server_.reset();
    fs::remove_all(dir_);
  }
  std::string dir_;
  std::unique_ptr<ServerProcess> server_;
  int port_ = 0;
};

std::string raw_post(const std::string& path, const std::string& type, const std::string& body) {
  return "POST " + path + " HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: " + type +
         "\r\nContent-Length: " + std::to_string(body.size()) + "\r\nConnection: close\r\n\r\n" + body;
}
std::string raw_get(const std::string& path) {
  return "GET " + path + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n";
}

TEST_F(ServeSecurity, HostileRequestsAre4xxAndStoreNothing) {
  const std::string sessions = "/api/v1/sessions";
  // Oversized bodies: refused before they are read (a lying Content-Length too).
  EXPECT_EQ(post(port_, sessions, {{"participant", "P1"}, {"pad", std::string(200 * 1024, 'x')}}).status, 413);
  EXPECT_EQ(raw_request(port_, "POST " + sessions + " HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
                               "Content-Length: 100000000\r\n\r\n" + std::string(70000, ' ')),
            413);
  // Not JSON, not JSON's type, wrong types, unknown keys, ids that are not ids.
  EXPECT_EQ(raw_request(port_, raw_post(sessions, "application/json", "{\"participant\": ")), 400);
  EXPECT_EQ(raw_request(port_, raw_post(sessions, "text/plain", "{\"participant\": \"P1\"}")), 415);
  for (const nlohmann::json& bad :
       {nlohmann::json::array({"P1"}), nlohmann::json{{"participant", 5}}, nlohmann::json{{"participant", nullptr}},
        nlohmann::json{{"participant", "../../etc/passwd"}}, nlohmann::json{{"participant", "P1'; DROP TABLE session;--"}},
        nlohmann::json{{"participant", "<script>alert(1)</script>"}}, nlohmann::json{{"participant", ""}},
        nlohmann::json{{"participant", "P1"}, {"admin", true}},
        nlohmann::json{{"participant", "P1"}, {"display", {{"width", "wide"}}}},
        nlohmann::json{{"participant", "P1"}, {"study", std::string(300, 's')}}})
    EXPECT_EQ(post(port_, sessions, bad).status, 400) << bad.dump();
  // Unknown and malformed tokens.
  const std::string unknown = std::string(64, 'a');
  EXPECT_EQ(get(port_, sessions + "/" + unknown + "/screen").status, 404);
  EXPECT_EQ(post(port_, sessions + "/" + unknown + "/attempts", {{"attempt_id", "x"}}).status, 404);
  EXPECT_EQ(get(port_, sessions + "/P1/screen").status, 404);
  EXPECT_EQ(get(port_, sessions + "/" + std::string(64, 'A') + "/screen").status, 404);
  EXPECT_EQ(get(port_, "/api/v1/nothing").status, 404);
  EXPECT_EQ(sqlite_files(dir_ + "/sessions"), 0);

  // A real session: attempts with wrong types or impossible content change nothing.
  HttpReply s = post(port_, sessions, {{"participant", "P1"}});
  ASSERT_EQ(s.status, 201);
  const std::string base = sessions + "/" + s.body["token"].get<std::string>();
  HttpReply trial = post(port_, base + "/proceed", {{"screen_id", s.body["screen"]["screen_id"]}});
  ASSERT_EQ(trial.body["kind"], "trial");
  const auto& t = trial.body["trial"];
  nlohmann::json good{{"attempt_id", "hostile-0001"}, {"trial", t["trial"]}, {"attempt", t["attempt"]},
                      {"slot", t["slot"]}, {"onset_ms", 10.0},
                      {"clicks", {{{"position", 0}, {"t_ms", 500.0}}, {{"position", 1}, {"t_ms", 900.0}}}}};
  std::vector<nlohmann::json> bad_attempts;
  for (auto f : std::vector<std::function<void(nlohmann::json&)>>{
           [](auto& j) { j["trial"] = "1"; }, [](auto& j) { j["clicks"][0]["position"] = 7; },
           [](auto& j) { j["clicks"] = "0,1"; }, [](auto& j) { j["chosen"] = "M1"; },
           [](auto& j) { j["attempt_id"] = "'; DELETE FROM attempt; --"; }, [](auto& j) { j.erase("slot"); },
           [](auto& j) { j["onset_ms"] = -5; }, [](auto& j) { j["clicks"].erase(1); }}) {
    nlohmann::json j = good;
    f(j);
    bad_attempts.push_back(j);
  }
  for (const auto& j : bad_attempts) EXPECT_EQ(post(port_, base + "/attempts", j).status, 400) << j.dump();
  // Not the trial shown (another slot): 409, nothing recorded.
  nlohmann::json other = good;
  other["slot"] = t["slot"].get<int>() + 5;
  EXPECT_EQ(post(port_, base + "/attempts", other).status, 409);
  EXPECT_EQ(post(port_, base + "/proceed", {{"screen_id", 3}}).status, 400);
  auto d = plm::schema::SessionDb::open_read_only(dir_ + "/sessions/P1.sqlite");
  ASSERT_TRUE(d);
  EXPECT_TRUE(d->attempts()->empty());
  EXPECT_EQ(sqlite_files(dir_ + "/sessions"), 1);
  // The real answer still goes in.
  EXPECT_EQ(post(port_, base + "/attempts", good).status, 200);
}

TEST_F(ServeSecurity, StaticFilesOnlyFromTheClientFolder) {
  EXPECT_EQ(raw_request(port_, raw_get("/")), 200);
  EXPECT_EQ(raw_request(port_, raw_get("/app.js")), 200);
  for (const char* p : {"/../CMakeLists.txt", "/%2e%2e/CMakeLists.txt", "/%2e%2e%2fCMakeLists.txt",
                        "/..%2f..%2fREADME.md", "/web/../CMakeLists.txt", "//etc/passwd", "/.%2e/README.md",
                        "/%2E%2E/%2E%2E/etc/passwd", "/index.html%00.txt", "/../../../../etc/passwd",
                        "/..\\..\\CMakeLists.txt", "/serve/main.cpp"}) {
    const int status = raw_request(port_, raw_get(p));
    EXPECT_GE(status, 400) << p;
    EXPECT_LT(status, 500) << p;
  }
}

TEST_F(ServeSecurity, AdminProgressNeedsTheTokenAndNeverShowsIt) {
  const std::string path = "/api/v1/admin/progress";
  EXPECT_EQ(get(port_, path).status, 401);
  EXPECT_EQ(get(port_, path, {{"Authorization", "Bearer wrong-token-wrong-token"}}).status, 403);
  EXPECT_EQ(get(port_, path, {{"Authorization", "Bearer " + kAdminToken + "x"}}).status, 403);
  EXPECT_EQ(get(port_, path, {{"Authorization", "Bearer " + kAdminToken.substr(1)}}).status, 403);
  EXPECT_EQ(get(port_, path, {{"Authorization", "Basic " + kAdminToken}}).status, 401);
  // Participant strings that look like SQL and HTML are data: stored as given.
  const std::string evil = "x'); DROP TABLE attempt; --<script>alert(1)</script>";
  HttpReply s = post(port_, "/api/v1/sessions", {{"participant", "P9"}, {"study", evil}, {"session", evil}});
  ASSERT_EQ(s.status, 201);
  HttpReply ok = get(port_, path, {{"Authorization", "Bearer " + kAdminToken}});
  ASSERT_EQ(ok.status, 200);
  EXPECT_EQ(ok.body["sessions"]["started"], 1);
  EXPECT_EQ(ok.body["sessions"]["running"], 1);
  EXPECT_EQ(ok.body["trials"]["answered"], 0);
  EXPECT_TRUE(ok.body["median_rt_ms"].is_null());
  auto d = plm::schema::SessionDb::open_read_only(dir_ + "/sessions/P9.sqlite");
  ASSERT_TRUE(d) << d.error().to_string();
  bool found = false;
  const auto events = d->events();
  ASSERT_TRUE(events);
  for (const auto& e : *events)
    if (e.kind == "online_ids") found = nlohmann::json::parse(e.detail)["study"] == evil;
  EXPECT_TRUE(found);
  EXPECT_TRUE(d->attempts());  // the attempt table is still there
  server_->kill_now(SIGTERM);
  EXPECT_EQ(server_->stdout_text().find(kAdminToken), std::string::npos);
  EXPECT_EQ(server_->stderr_text().find(kAdminToken), std::string::npos);
}

TEST(ServeCli, BadInputExitsTwoWithOneLineNamingIt) {
  const std::string dir = temp_dir("cli");
  write_file(dir + "/short.token", "short\n");
  write_file(dir + "/a-file", "x");
  write_file(dir + "/bad-online.json", "{\"online\": {\"completion_url\": \"javascript:alert(1)\"}}");
  write_file(dir + "/bad-type.json", "{\"trials\": \"63\"}");
  const std::string db = dir + "/sessions";
  struct Case {
    std::vector<std::string> args;
    std::string named;
  };
  const std::vector<Case> cases{
      {{}, "--db"},
      {{"--db", db, "--stimuli", dir + "/nope.json"}, "nope.json"},
      {{"--db", db, "--config", dir + "/missing.json"}, "missing.json"},
      {{"--db", db, "--config", dir + "/bad-online.json"}, "online.completion_url"},
      {{"--db", db, "--config", dir + "/bad-type.json"}, "trials"},
      {{"--db", db, "--listen", "127.0.0.1:99999"}, "--listen"},
      {{"--db", db, "--listen", "everywhere"}, "--listen"},
      {{"--db", db, "--admin-token-file", dir + "/none.token"}, "none.token"},
      {{"--db", db, "--admin-token-file", dir + "/short.token"}, "short.token"},
      {{"--db", dir + "/a-file"}, "a-file"},
      {{"--db", dir + "/no/such/parent"}, "no/such/parent"},
      {{"--db", db, "--bogus"}, "--bogus"},
      {{"--db", db, "--threads", "0"}, "--threads"},
  };
  for (const auto& c : cases) {
    const pid_t pid = proc::spawn(serve_exe(), c.args, dir + "/out", dir + "/err");
    EXPECT_EQ(proc::wait_exit(pid), 2) << c.named;
    const std::string err = read_file(dir + "/err");
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
    EXPECT_NE(err.find(c.named), std::string::npos) << err;
    EXPECT_EQ(err.find("terminate"), std::string::npos) << err;
  }
  // Loopback unless told otherwise, as --help says.
  const pid_t help = proc::spawn(serve_exe(), {"--help"}, dir + "/out", dir + "/err");
  EXPECT_EQ(proc::wait_exit(help), 0);
  EXPECT_NE(read_file(dir + "/out").find("--listen TEXT=127.0.0.1:8080"), std::string::npos) << read_file(dir + "/out");
  // A port in use: the second server says so.
  ServerProcess first(dir, {"--db", db});
  ASSERT_TRUE(first.start()) << first.stderr_text();
  const pid_t pid = proc::spawn(serve_exe(), {"--db", db, "--listen", "127.0.0.1:" + std::to_string(first.port())},
                                dir + "/out", dir + "/err");
  EXPECT_EQ(proc::wait_exit(pid), 2);
  const std::string err = read_file(dir + "/err");
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_NE(err.find("--listen"), std::string::npos) << err;
  // SIGTERM: exit 0 with everything recorded.
  EXPECT_EQ(first.kill_now(SIGTERM), 0);
  EXPECT_EQ(sqlite_files(db), 0);
  fs::remove_all(dir);
}

}  // namespace
