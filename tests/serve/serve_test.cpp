// plm-serve end to end: the real executable on a free loopback port, driven
// over HTTP by the lab's simulated observers; the databases read back through
// the schema layer and by the plm-analyze executable.
#include <gtest/gtest.h>

#include <set>

#include "schema/session_db.h"
#include "stimuli/procedural_walker.h"
// Last: httplib.h (through the harness) must come after every Eigen header.
#include "serve_harness.h"

namespace {

using namespace serve_test;


std::vector<std::string> folder_serve_args(const std::string& dir, const std::string& study) {
  return {"--stimuli", "default21", "--config", study, "--db", dir + "/sessions", "--threads", "48"};
}

std::vector<plm::schema::AttemptRecord> attempts_of(const std::string& db) {
  auto d = plm::schema::SessionDb::open_read_only(db);
  EXPECT_TRUE(d) << d.error().to_string();
  if (!d) return {};
  return *d->attempts();
}

// Every acknowledged attempt is in the database with the answer the client was given.
void expect_recorded(const std::vector<Acknowledged>& acked, const std::vector<plm::schema::AttemptRecord>& rec) {
  for (const auto& a : acked) {
    bool found = false;
    for (const auto& r : rec)
      if (r.practice == a.practice && r.trial == a.trial && r.attempt == a.attempt) {
        found = true;
        EXPECT_EQ(plm::schema::to_string(r.outcome), a.outcome);
        EXPECT_EQ(r.chosen_1, a.chosen_1);
        EXPECT_EQ(r.chosen_2, a.chosen_2);
      }
    EXPECT_TRUE(found) << "acknowledged trial " << a.trial << " attempt " << a.attempt << " not in the database";
  }
}

// plm-analyze run in `dir` (its output in analyze.out and analyze.err there); its exit code.
int analyze_exit_code(const std::vector<std::string>& args, const std::string& dir) {
  const pid_t pid = proc::spawn(analyze_exe(), args, dir + "/analyze.out", dir + "/analyze.err");
  return proc::wait_exit(pid);
}

TEST(ServeSession, FullSessionCompletesAndPlmAnalyzeReadsTheFolder) {
  const std::string dir = temp_dir("full");
  ServerProcess server(dir, folder_serve_args(dir, write_study(dir)));
  ASSERT_TRUE(server.start()) << server.stderr_text();
  const int port = server.port();
  SimulatedParticipant p("P01", style_observer(11), port);
  ASSERT_TRUE(p.run()) << p.end_screen().dump();
  EXPECT_EQ(p.end_screen()["status"], "completed");
  EXPECT_EQ(p.end_screen()["completion"]["code"], "C0MPL3TE");
  EXPECT_EQ(p.duplicates_seen(), 0);

  const std::string db = dir + "/sessions/P01.sqlite";
  auto d = plm::schema::SessionDb::open_read_only(db);
  ASSERT_TRUE(d) << d.error().to_string();
  auto info = d->session();
  ASSERT_TRUE(info);
  EXPECT_EQ(info->status, plm::schema::SessionStatus::completed);
  EXPECT_EQ(info->mode, "online");
  EXPECT_EQ(info->participant, "P01");
  EXPECT_EQ(info->stimulus_set_hash, default21_set().hash);
  EXPECT_DOUBLE_EQ(info->refresh_hz, 60.0);
  const auto rec = *d->attempts();
  EXPECT_EQ(answered_trials(rec), 63);
  EXPECT_EQ(rec.size(), p.acknowledged().size());
  expect_recorded(p.acknowledged(), rec);
  for (const auto& r : rec) EXPECT_EQ(r.responder, "person");
  // The response times are the page's click-time differences (the observer's log-normal ones).
  for (const auto& r : rec) {
    if (r.outcome == plm::schema::Outcome::answered) {
      EXPECT_GT(*r.second_click_s, *r.first_click_s);
    }
  }

  // A completed participant is refused, with the completion code to show again.
  HttpReply again = post(port, "/api/v1/sessions", {{"participant", "P01"}});
  EXPECT_EQ(again.status, 409);
  EXPECT_EQ(again.body["error"], "completed");
  EXPECT_EQ(answered_trials(attempts_of(db)), 63);

  // plm-analyze reads the folder as it reads a lab's.
  ASSERT_EQ(analyze_exit_code({"export", dir + "/sessions", "--csv", dir + "/trials.csv"}, dir), 0)
      << read_file(dir + "/analyze.err");
  const std::string csv = read_file(dir + "/trials.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), long(rec.size()) + 1);
  EXPECT_NE(csv.find(info->uuid), std::string::npos);
  // The lab's per-session CSV beside the database.
  EXPECT_TRUE(fs::exists(dir + "/sessions/P01.csv"));
  EXPECT_EQ(server.kill_now(SIGTERM), 0);
  fs::remove_all(dir);
}

TEST(ServeSession, RetriedAttemptCommitsOnceAndAnswersTheSame) {
  const std::string dir = temp_dir("retry");
  ServerProcess server(dir, folder_serve_args(dir, write_study(dir, 5)));
  ASSERT_TRUE(server.start()) << server.stderr_text();
  const int port = server.port();
  HttpReply s = post(port, "/api/v1/sessions", {{"participant", "P02"}});
  ASSERT_EQ(s.status, 201) << s.body.dump();
  const std::string token = s.body["token"];
  const std::string base = "/api/v1/sessions/" + token;
  // Page reload: the same participant gets the same session back.
  HttpReply reload = post(port, "/api/v1/sessions", {{"participant", "P02"}});
  EXPECT_EQ(reload.status, 200);
  EXPECT_EQ(reload.body["token"], token);
  HttpReply screen = post(port, base + "/proceed", {{"screen_id", s.body["screen"]["screen_id"]}});
  ASSERT_EQ(screen.body["kind"], "trial") << screen.body.dump();
  const auto& t = screen.body["trial"];
  const nlohmann::json report{{"attempt_id", "retry-000001"}, {"trial", t["trial"]}, {"attempt", t["attempt"]},
                              {"slot", t["slot"]}, {"onset_ms", 5000.0},
                              {"clicks", {{{"position", 1}, {"t_ms", 6200.0}}, {{"position", 2}, {"t_ms", 7000.0}}}}};
  HttpReply first = post(port, base + "/attempts", report);
  ASSERT_EQ(first.status, 200) << first.body.dump();
  EXPECT_EQ(first.body["outcome"], "answered");
  EXPECT_EQ(first.body["chosen"], (nlohmann::json{t["walkers"][1], t["walkers"][2]}));
  EXPECT_DOUBLE_EQ(first.body["rt_ms"].get<double>(), 2000.0);
  EXPECT_DOUBLE_EQ(first.body["first_click_ms"].get<double>(), 1200.0);
  // The same attempt again (a lost reply): the same answer, nothing new stored.
  HttpReply second = post(port, base + "/attempts", report);
  EXPECT_EQ(second.status, 200);
  EXPECT_EQ(second.body, first.body);
  // Another id for the same trial attempt, other clicks: still the recorded answer.
  nlohmann::json other = report;
  other["attempt_id"] = "retry-000002";
  other["clicks"] = {{{"position", 0}, {"t_ms", 5100.0}}, {{"position", 3}, {"t_ms", 5200.0}}};
  HttpReply third = post(port, base + "/attempts", other);
  EXPECT_EQ(third.status, 200);
  EXPECT_EQ(third.body["chosen"], first.body["chosen"]);
  const auto rec = attempts_of(dir + "/sessions/P02.sqlite");
  ASSERT_EQ(rec.size(), 1u);
  EXPECT_EQ(rec[0].chosen_1, t["walkers"][1]);
  EXPECT_NEAR(*rec[0].second_click_s, 2.0, 1e-9);
  // A click past the limit: the scheduler, not the page, decides it timed out.
  HttpReply next = get(port, base + "/screen");
  const auto& n = next.body["trial"];
  HttpReply late = post(port, base + "/attempts",
                        {{"attempt_id", "retry-000003"}, {"trial", n["trial"]}, {"attempt", n["attempt"]},
                         {"slot", n["slot"]}, {"onset_ms", 9000.0},
                         {"clicks", {{{"position", 0}, {"t_ms", 9500.0}}, {{"position", 1}, {"t_ms", 19500.0}}}}});
  EXPECT_EQ(late.status, 200);
  EXPECT_EQ(late.body["outcome"], "timeout");
  server.kill_now(SIGTERM);
  fs::remove_all(dir);
}

// Answered real trials in a database, -1 while it cannot be read (for polling).
int answered_now(const std::string& db) {
  auto d = plm::schema::SessionDb::open_read_only(db);
  if (!d) return -1;
  auto a = d->attempts();
  return a ? answered_trials(*a) : -1;
}

TEST(ServeSession, KillNineMidSessionLosesNoAcknowledgedAttemptAndCountsNothingTwice) {
  const std::string dir = temp_dir("kill9");
  ServerProcess server(dir, folder_serve_args(dir, write_study(dir)));
  ASSERT_TRUE(server.start()) << server.stderr_text();
  const int port = server.port();
  std::vector<std::unique_ptr<SimulatedParticipant>> ps;
  for (int i = 0; i < 3; ++i) {
    ps.push_back(std::make_unique<SimulatedParticipant>("K" + std::to_string(i), style_observer(100 + i), port));
    ASSERT_TRUE(ps.back()->run(20));  // 20 attempts acknowledged, then the server dies
  }
  EXPECT_EQ(server.kill_now(SIGKILL), 128 + SIGKILL);
  // The clients go on against the dead server (retrying), it comes back,
  // and is killed once more while they answer.
  std::vector<std::thread> threads;
  std::atomic<int> ok{0};
  for (auto& p : ps) {
    p->set_pause_ms(10);  // ~0.3 s for the rest of a session: the second kill lands mid-session
    threads.emplace_back([&, q = p.get()] { ok += q->run(); });
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  ASSERT_TRUE(server.start()) << server.stderr_text();
  ASSERT_EQ(server.port(), port);
  EXPECT_TRUE(proc::poll_until([&] { return answered_now(dir + "/sessions/K0.sqlite") >= 30; }, 30));
  EXPECT_EQ(server.kill_now(SIGKILL), 128 + SIGKILL);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  ASSERT_TRUE(server.start()) << server.stderr_text();
  for (auto& t : threads) t.join();
  EXPECT_EQ(ok.load(), 3);
  for (int i = 0; i < 3; ++i) {
    const auto& p = *ps[size_t(i)];
    const std::string db = dir + "/sessions/K" + std::to_string(i) + ".sqlite";
    const auto rec = attempts_of(db);
    EXPECT_EQ(p.end_screen()["status"], "completed");
    EXPECT_EQ(answered_trials(rec), 63) << db;
    EXPECT_EQ(p.duplicates_seen(), 0);
    EXPECT_GT(p.retries(), 0);  // the client did see the server go away
    expect_recorded(p.acknowledged(), rec);
    std::set<std::tuple<bool, int, int>> keys;
    for (const auto& r : rec) EXPECT_TRUE(keys.insert({r.practice, r.trial, r.attempt}).second) << "twice: " << r.trial;
    // The kills are in the record, as the lab runner records a crash (the
    // second one only where the session was still running then).
    auto d = plm::schema::SessionDb::open_read_only(db);
    ASSERT_TRUE(d);
    const auto events = d->events();
    ASSERT_TRUE(events);
    int crashes = 0;
    for (const auto& e : *events) crashes += e.kind == "crashed";
    EXPECT_GE(crashes, 1) << db;
    EXPECT_LE(crashes, 2) << db;
  }
  // plm-analyze accepts every session (it refuses a trial answered twice).
  EXPECT_EQ(analyze_exit_code({"export", dir + "/sessions", "--csv", dir + "/trials.csv"}, dir), 0)
      << read_file(dir + "/analyze.err");
  server.kill_now(SIGTERM);
  fs::remove_all(dir);
}

// An attempt committed just before the server died, its reply lost: the
// client's retry after the restart (on a new token) gets the recorded answer.
TEST(ServeSession, RetryAfterKillNineIsAnsweredFromTheRecord) {
  const std::string dir = temp_dir("restart-retry");
  ServerProcess server(dir, folder_serve_args(dir, write_study(dir, 5)));
  ASSERT_TRUE(server.start()) << server.stderr_text();
  const int port = server.port();
  HttpReply s = post(port, "/api/v1/sessions", {{"participant", "R1"}});
  ASSERT_EQ(s.status, 201);
  const std::string base = "/api/v1/sessions/" + s.body["token"].get<std::string>();
  HttpReply screen = post(port, base + "/proceed", {{"screen_id", s.body["screen"]["screen_id"]}});
  const auto t = screen.body["trial"];
  const nlohmann::json report{{"attempt_id", "restart-0001"}, {"trial", t["trial"]}, {"attempt", t["attempt"]},
                              {"slot", t["slot"]}, {"onset_ms", 100.0},
                              {"clicks", {{{"position", 3}, {"t_ms", 900.0}}, {{"position", 0}, {"t_ms", 1400.0}}}}};
  HttpReply first = post(port, base + "/attempts", report);
  ASSERT_EQ(first.status, 200);
  EXPECT_EQ(server.kill_now(SIGKILL), 128 + SIGKILL);
  ASSERT_TRUE(server.start()) << server.stderr_text();
  // The old token is gone with the process; the session itself is not.
  EXPECT_EQ(post(port, base + "/attempts", report).status, 404);
  HttpReply again = post(port, "/api/v1/sessions", {{"participant", "R1"}});
  ASSERT_EQ(again.status, 200) << again.body.dump();
  EXPECT_EQ(again.body["resumed"], true);
  EXPECT_NE(again.body["token"], s.body["token"]);
  const std::string base2 = "/api/v1/sessions/" + again.body["token"].get<std::string>();
  HttpReply retry = post(port, base2 + "/attempts", report);
  ASSERT_EQ(retry.status, 200) << retry.body.dump();
  EXPECT_EQ(retry.body, first.body);
  const auto rec = attempts_of(dir + "/sessions/R1.sqlite");
  EXPECT_EQ(rec.size(), 1u);
  // The session goes on at the next trial, after the instructions again.
  HttpReply next = get(port, base2 + "/screen");
  EXPECT_EQ(next.body["kind"], "instructions");
  HttpReply trial2 = post(port, base2 + "/proceed", {{"screen_id", next.body["screen_id"]}});
  EXPECT_EQ(trial2.body["trial"]["trial"], 2);
  server.kill_now(SIGTERM);
  fs::remove_all(dir);
}

TEST(ServeLoad, TwentyConcurrentParticipantsComplete) {
  const std::string dir = temp_dir("load");
  const std::string admin = dir + "/admin.token";
  write_file(admin, "s3cret-admin-token-0123456789\n");
  std::vector<std::string> args = folder_serve_args(dir, write_study(dir));
  args.insert(args.end(), {"--admin-token-file", admin});
  ServerProcess server(dir, args);
  ASSERT_TRUE(server.start()) << server.stderr_text();
  const int port = server.port();
  constexpr int kParticipants = 20;
  std::vector<std::unique_ptr<SimulatedParticipant>> ps;
  for (int i = 0; i < kParticipants; ++i)
    ps.push_back(std::make_unique<SimulatedParticipant>("L" + std::to_string(i), style_observer(200 + i), port));
  std::vector<std::thread> threads;
  std::atomic<int> ok{0};
  for (auto& p : ps) threads.emplace_back([&, q = p.get()] { ok += q->run(); });
  for (auto& t : threads) t.join();
  EXPECT_EQ(ok.load(), kParticipants);
  int total = 0;
  for (int i = 0; i < kParticipants; ++i) {
    const auto rec = attempts_of(dir + "/sessions/L" + std::to_string(i) + ".sqlite");
    EXPECT_EQ(answered_trials(rec), 63);
    expect_recorded(ps[size_t(i)]->acknowledged(), rec);
    total += answered_trials(rec);
  }
  // The admin's progress counts them.
  HttpReply prog = get(port, "/api/v1/admin/progress", {{"Authorization", "Bearer s3cret-admin-token-0123456789"}});
  ASSERT_EQ(prog.status, 200);
  EXPECT_EQ(prog.body["sessions"]["started"], kParticipants);
  EXPECT_EQ(prog.body["sessions"]["completed"], kParticipants);
  EXPECT_EQ(prog.body["trials"]["answered"], total);
  EXPECT_GT(prog.body["median_rt_ms"].get<double>(), 1000.0);
  // The whole analysis over the folder.
  EXPECT_EQ(analyze_exit_code({dir + "/sessions", "--out", dir + "/results"}, dir), 0) << read_file(dir + "/analyze.err");
  EXPECT_TRUE(fs::exists(dir + "/results/matrix.json"));
  server.kill_now(SIGTERM);
  fs::remove_all(dir);
}

}  // namespace

namespace {

// The stimuli answer (2.2 MB) is compressed once at start-up: gzip where the
// browser accepts it, never per request (brotli, what browsers ask for
// behind HTTPS, took 26 s of CPU for each page load).
TEST(ServeStimuli, AnswerIsGzipCompressedOnceAndNeverBrotli) {
  const std::string dir = temp_dir("stimuli-gzip");
  ServerProcess server(dir, folder_serve_args(dir, write_study(dir)));
  ASSERT_TRUE(server.start()) << server.stderr_text();
  auto fetch = [&](const std::string& accept) {
    httplib::Client c = client(server.port());
    c.set_decompress(false);  // the bytes as sent
    httplib::Headers h;
    if (!accept.empty()) h.emplace("Accept-Encoding", accept);
    auto r = c.Get("/api/v1/stimuli", h);
    EXPECT_TRUE(r && r->status == 200);
    return r ? std::pair{r->get_header_value("Content-Encoding"), r->body} : std::pair{std::string("?"), std::string()};
  };
  const auto [plain_enc, plain] = fetch("identity");
  EXPECT_EQ(plain_enc, "");
  const auto body = nlohmann::json::parse(plain, nullptr, false);
  ASSERT_FALSE(body.is_discarded());
  EXPECT_EQ(body["walkers"].size(), 21u);
  for (const std::string accept : {"gzip, deflate, br", "br;q=1.0, gzip;q=0.8"}) {
    const auto [enc, bytes] = fetch(accept);
    EXPECT_EQ(enc, "gzip") << accept;
    ASSERT_GE(bytes.size(), 2u);
    EXPECT_EQ(static_cast<unsigned char>(bytes[0]), 0x1f) << accept;
    EXPECT_EQ(static_cast<unsigned char>(bytes[1]), 0x8b) << accept;
    EXPECT_LT(bytes.size(), plain.size() * 3 / 4) << accept;  // base64 floats: about 73 %
  }
  // Brotli only, or gzip refused: the plain body, not compressed per request.
  for (const std::string accept : {"br", "gzip;q=0, br"}) {
    const auto [enc, bytes] = fetch(accept);
    EXPECT_EQ(enc, "") << accept;
    EXPECT_EQ(bytes, plain) << accept;
  }
  // A client that decompresses gets the same JSON from the gzip answer.
  httplib::Client c = client(server.port());
  auto r = c.Get("/api/v1/stimuli", httplib::Headers{{"Accept-Encoding", "gzip"}});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->body, plain);
}

}  // namespace
