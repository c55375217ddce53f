// plm-serve's admin side and its bounds: the session list and the download
// of a consistent copy of a session's database (token-protected, nothing of
// it reachable with a participant's token), the admin page's files, idle
// sessions leaving memory and resuming, and the per-address limit on session
// starts (the limiter itself on a synthetic clock).
#include <gtest/gtest.h>

#include "serve/rate_limit.h"
// Last: httplib.h (through the harness) must come after every Eigen header.
#include "serve_harness.h"

namespace {

using namespace serve_test;

const std::string kAdmin = "admin-test-token-0123456789abcdef";
const httplib::Headers kAuth{{"Authorization", "Bearer " + kAdmin}};

class ServeAdmin : public ::testing::Test {
 protected:
  // A server on a 5-trial study with the admin token and `extra` options.
  void start(const std::vector<std::string>& extra = {}) {
    dir_ = temp_dir(::testing::UnitTest::GetInstance()->current_test_info()->name());
    write_file(dir_ + "/admin.token", kAdmin + "\n");
    std::vector<std::string> args{"--config", write_study(dir_, 5), "--db", dir_ + "/sessions",
                                  "--admin-token-file", dir_ + "/admin.token"};
    args.insert(args.end(), extra.begin(), extra.end());
    server_ = std::make_unique<ServerProcess>(dir_, args);
    ASSERT_TRUE(server_->start()) << server_->stderr_text();
    port_ = server_->port();
  }
  void TearDown() override {
    server_.reset();
    if (!dir_.empty()) fs::remove_all(dir_);
  }
  std::string db(const std::string& participant) const { return dir_ + "/sessions/" + participant + ".sqlite"; }
  std::string dir_;
  std::unique_ptr<ServerProcess> server_;
  int port_ = 0;
};

httplib::Result download(int port, const std::string& participant, const httplib::Headers& h) {
  auto c = client(port);
  return c.Get(("/api/v1/admin/sessions/" + participant).c_str(), h);
}

nlohmann::json listing_of(const nlohmann::json& list, const std::string& participant) {
  for (const auto& s : list["sessions"])
    if (s["participant"] == participant) return s;
  return nullptr;
}

TEST_F(ServeAdmin, ListsSessionsAndDownloadsAConsistentCopyWhileItRuns) {
  start();
  SimulatedParticipant done("DONE1", style_observer(1), port_);
  ASSERT_TRUE(done.run());
  SimulatedParticipant running("RUN1", style_observer(2), port_);
  ASSERT_TRUE(running.run(3));  // 3 attempts acknowledged, the session stays open

  HttpReply list = get(port_, "/api/v1/admin/sessions", kAuth);
  ASSERT_EQ(list.status, 200) << list.body.dump();
  ASSERT_EQ(list.body["sessions"].size(), 2u);
  EXPECT_EQ(listing_of(list.body, "DONE1")["status"], "completed");
  EXPECT_EQ(listing_of(list.body, "DONE1")["answered"], 5);
  EXPECT_EQ(listing_of(list.body, "RUN1")["status"], "running");
  EXPECT_EQ(listing_of(list.body, "RUN1")["answered"], answered_trials(recorded_attempts(db("RUN1"))));

  // The copy of the running session: one file on its own (no -wal beside
  // it), holding every acknowledged attempt, and only that participant's session.
  auto r = download(port_, "RUN1", kAuth);
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200) << r->body;
  EXPECT_EQ(r->get_header_value("Content-Type"), "application/vnd.sqlite3");
  EXPECT_EQ(r->get_header_value("Content-Disposition"), "attachment; filename=\"RUN1.sqlite\"");
  const std::string copy = dir_ + "/copy/RUN1.sqlite";
  fs::create_directories(dir_ + "/copy");
  write_file(copy, r->body);
  auto d = plm::schema::SessionDb::open_read_only(copy);
  ASSERT_TRUE(d) << d.error().to_string();
  auto uuids = d->session_uuids();
  ASSERT_TRUE(uuids);
  ASSERT_EQ(uuids->size(), 1u);
  EXPECT_EQ(d->session()->participant, "RUN1");
  const auto rec = *d->attempts();
  EXPECT_EQ(rec.size(), running.acknowledged().size());
  EXPECT_EQ(unrecorded(running.acknowledged(), rec), 0);
  EXPECT_FALSE(fs::exists(copy + "-wal"));

  // The session goes on after the copy was taken (the copy held no lock).
  ASSERT_TRUE(running.run());
  EXPECT_EQ(running.end_screen()["status"], "completed");
  auto after = download(port_, "RUN1", kAuth);
  ASSERT_TRUE(after);
  write_file(copy, after->body);
  EXPECT_EQ(answered_trials(recorded_attempts(copy)), 5);
}

TEST_F(ServeAdmin, EveryAdminRouteNeedsTheAdminTokenNotAParticipants) {
  start();
  HttpReply s = post(port_, "/api/v1/sessions", {{"participant", "P1"}});
  ASSERT_EQ(s.status, 201);
  const std::string participant_token = s.body["token"];
  for (const std::string path : {"/api/v1/admin/progress", "/api/v1/admin/sessions", "/api/v1/admin/sessions/P1"}) {
    EXPECT_EQ(get(port_, path).status, 401) << path;
    EXPECT_EQ(get(port_, path, {{"Authorization", "Bearer " + participant_token}}).status, 403) << path;
    EXPECT_EQ(get(port_, path, {{"Authorization", "Bearer " + kAdmin + "0"}}).status, 403) << path;
    EXPECT_EQ(get(port_, path, {{"Authorization", kAdmin}}).status, 401) << path;
    // The token in the URL is not a credential (it would land in logs and histories).
    EXPECT_EQ(get(port_, path + "?token=" + kAdmin).status, 401) << path;
  }
  // Refused downloads send no bytes of the file.
  auto r = download(port_, "P1", {{"Authorization", "Bearer " + participant_token}});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->body.find("SQLite format"), std::string::npos);
  // Ids that are not participants' never name a file.
  for (const std::string& bad : std::vector<std::string>{"%2e%2e", "P1.sqlite", "P1%00", "P1%20", std::string(65, 'a')}) {
    HttpReply b = get(port_, "/api/v1/admin/sessions/" + bad, kAuth);
    EXPECT_EQ(b.status, 400) << bad;
    EXPECT_EQ(b.body["error"], "bad_participant") << bad;
  }
  // An encoded slash is another path once decoded: no such endpoint.
  auto slash = download(port_, "..%2fadmin.token", kAuth);
  ASSERT_TRUE(slash);
  EXPECT_EQ(slash->status, 404);
  EXPECT_EQ(slash->body.find(kAdmin), std::string::npos);
  EXPECT_EQ(get(port_, "/api/v1/admin/sessions/NOBODY", kAuth).status, 404);
  // A participant's own routes show only its session: no other id in them.
  SimulatedParticipant other("OTHER7", style_observer(3), port_);
  ASSERT_TRUE(other.run(1));
  HttpReply screen = get(port_, "/api/v1/sessions/" + participant_token + "/screen");
  ASSERT_EQ(screen.status, 200);
  EXPECT_EQ(screen.body.dump().find("OTHER7"), std::string::npos);
}

TEST_F(ServeAdmin, ThePageAndItsScriptAreServedAndKeepTheTokenOutOfUrlsAndStorage) {
  start();
  auto c = client(port_);
  auto page = c.Get("/admin.html");
  ASSERT_TRUE(page);
  ASSERT_EQ(page->status, 200);
  EXPECT_NE(page->get_header_value("Content-Type").find("text/html"), std::string::npos);
  EXPECT_NE(page->body.find("src=\"admin.js\""), std::string::npos);
  EXPECT_NE(page->body.find("type=\"password\""), std::string::npos);
  EXPECT_EQ(page->body.find("<script>"), std::string::npos);  // no inline script (the CSP forbids it)
  auto js = c.Get("/admin.js");
  ASSERT_TRUE(js);
  ASSERT_EQ(js->status, 200);
  EXPECT_NE(js->body.find("Authorization"), std::string::npos);
  for (const char* leak : {"localStorage", "sessionStorage", "document.cookie", "?token", "&token", "innerHTML"})
    EXPECT_EQ(js->body.find(leak), std::string::npos) << leak;
}

TEST_F(ServeAdmin, IdleSessionsLeaveMemoryAndResumeWhereTheyStopped) {
  start({"--idle-timeout", "1"});
  SimulatedParticipant p("IDLE1", style_observer(4), port_);
  ASSERT_TRUE(p.run(2));
  const std::string old_token = p.token();
  auto in_memory = [&] { return get(port_, "/api/v1/admin/progress", kAuth).body["sessions"]["in_memory"].get<int>(); };
  EXPECT_EQ(in_memory(), 1);
  ASSERT_TRUE(proc::poll_until([&] { return in_memory() == 0; }, 15));
  // The file stays, recorded as stopped (resumable), its lock released.
  auto status = [&] {
    auto d = plm::schema::SessionDb::open_read_only(db("IDLE1"));
    return d ? d->session()->status : plm::schema::SessionStatus::running;
  };
  EXPECT_TRUE(proc::poll_until([&] { return status() == plm::schema::SessionStatus::aborted; }, 5));
  auto d = plm::schema::SessionDb::open_read_only(db("IDLE1"));
  ASSERT_TRUE(d) << d.error().to_string();
  bool evicted = false;
  const auto events = d->events();
  ASSERT_TRUE(events);
  for (const auto& e : *events) evicted = evicted || (e.kind == "server_stop" && e.detail.rfind("idle", 0) == 0);
  EXPECT_TRUE(evicted);
  EXPECT_EQ(get(port_, "/api/v1/sessions/" + old_token + "/screen").body["error"], "unknown_session");
  // The participant comes back: the client starts again and the session resumes.
  ASSERT_TRUE(p.run());
  EXPECT_EQ(p.end_screen()["status"], "completed");
  EXPECT_NE(p.token(), old_token);
  const auto rec = recorded_attempts(db("IDLE1"));
  EXPECT_EQ(answered_trials(rec), 5);
  EXPECT_EQ(unrecorded(p.acknowledged(), rec), 0);
  EXPECT_EQ(recorded_twice(rec), 0);
}

TEST_F(ServeAdmin, SessionStartsPerAddressAreLimitedAndARefusalStoresNothing) {
  start({"--session-rate", "3"});
  std::string r1_token;
  for (const char* p : {"R1", "R2", "R3"}) {
    HttpReply s = post(port_, "/api/v1/sessions", {{"participant", p}});
    EXPECT_EQ(s.status, 201) << p;
    if (r1_token.empty()) r1_token = s.body.value("token", "");
  }
  auto c = client(port_);
  auto refused = c.Post("/api/v1/sessions", nlohmann::json{{"participant", "R4"}}.dump(), "application/json");
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->status, 429);
  EXPECT_EQ(nlohmann::json::parse(refused->body)["error"], "rate_limited");
  EXPECT_GE(std::stoi(refused->get_header_value("Retry-After")), 1);
  EXPECT_FALSE(fs::exists(db("R4")));
  // Every start counts, a page reload's too; the sessions' own requests do not.
  EXPECT_EQ(post(port_, "/api/v1/sessions", {{"participant", "R1"}}).status, 429);
  EXPECT_EQ(get(port_, "/api/v1/sessions/" + r1_token + "/screen").status, 200);
  HttpReply prog = get(port_, "/api/v1/admin/progress", kAuth);
  EXPECT_EQ(prog.body["sessions"]["started"], 3);
}

TEST(ServeLimitsCli, BadIdleTimeoutOrRateExitsTwoNamingTheOption) {
  const std::string dir = temp_dir("limits-cli");
  for (const auto& [args, named] : std::vector<std::pair<std::vector<std::string>, std::string>>{
           {{"--idle-timeout", "0"}, "--idle-timeout"},
           {{"--idle-timeout", "nan"}, "--idle-timeout"},
           {{"--session-rate", "-1"}, "--session-rate"},
           {{"--session-rate", "lots"}, "--session-rate"}}) {
    std::vector<std::string> a{"--db", dir + "/sessions"};
    a.insert(a.end(), args.begin(), args.end());
    EXPECT_EQ(proc::wait_exit(proc::spawn(serve_exe(), a, dir + "/out", dir + "/err")), 2) << args[1];
    const std::string err = read_file(dir + "/err");
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
    EXPECT_NE(err.find(named), std::string::npos) << err;
  }
  fs::remove_all(dir);
}

TEST(RateLimiter, BurstThenRefillPerAddress) {
  using plm::serve::RateLimiter;
  RateLimiter limit(60, 3);  // one a second, three at once
  const auto t0 = RateLimiter::Clock::time_point{} + std::chrono::hours(1);
  for (int i = 0; i < 3; ++i) EXPECT_FALSE(limit.take("10.0.0.1", t0)) << i;
  const auto wait = limit.take("10.0.0.1", t0);
  ASSERT_TRUE(wait);
  EXPECT_NEAR(*wait, 1.0, 1e-9);
  EXPECT_FALSE(limit.take("10.0.0.2", t0));  // another address has its own bucket
  EXPECT_TRUE(limit.take("10.0.0.1", t0 + std::chrono::milliseconds(500)));
  EXPECT_FALSE(limit.take("10.0.0.1", t0 + std::chrono::milliseconds(1600)));
  // Full buckets are forgotten; a bucket still refilling is kept.
  limit.forget_idle(t0 + std::chrono::seconds(3));
  EXPECT_EQ(limit.addresses(), 1u);
  limit.forget_idle(t0 + std::chrono::seconds(10));
  EXPECT_EQ(limit.addresses(), 0u);
  RateLimiter off(0, 0);
  for (int i = 0; i < 1000; ++i) EXPECT_FALSE(off.take("10.0.0.1", t0));
}

}  // namespace
