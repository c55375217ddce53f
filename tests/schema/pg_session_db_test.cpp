// Session records in PostgreSQL, against a throw-away cluster started by the
// test (tests/common/pg_cluster.h); skipped where the server is not installed.
#include "schema/pg_session_db.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include "pg_cluster.h"
#include "schema/session_db.h"
#include "temp_dir.h"

using namespace plm::schema;

namespace {

class PgStorage : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    cluster_ = new plm::test::PgCluster();
    why_not_ = cluster_->start();
  }
  static void TearDownTestSuite() {
    delete cluster_;
    cluster_ = nullptr;
  }
  void SetUp() override {
    if (!why_not_.empty()) GTEST_SKIP() << why_not_;
    // A database of its own per test: nothing carries over.
    static int n = 0;
    const std::string db = "t" + std::to_string(++n);
    ASSERT_TRUE(cluster_->create_database(db));
    url_ = cluster_->url(db);
  }
  static plm::test::PgCluster* cluster_;
  static std::string why_not_;
  std::string url_;
};
plm::test::PgCluster* PgStorage::cluster_ = nullptr;
std::string PgStorage::why_not_;

SessionInfo make_info(const std::string& participant) {
  SessionInfo i;
  i.uuid = new_uuid();
  i.participant = participant;
  i.started_at = utc_now_iso8601();
  i.seed = 1234567890123LL;
  i.design = "balanced";
  i.config_json = R"({"trials":63})";
  i.mode = "online";
  i.software_version = "test";
  i.stimulus_set_name = "default21";
  i.stimulus_set_hash = "abc123";
  i.walkers_json = R"([{"id":"M1"},{"id":"M2"},{"id":"F1"},{"id":"F2"}])";
  i.participant_index = 3;
  i.counterbalancing = "latin_square";
  i.position_rotation = 2;
  return i;
}

std::vector<PlannedScreen> make_plan(int n) {
  std::vector<PlannedScreen> plan;
  for (int s = 0; s < n; ++s) {
    PlannedScreen p;
    p.slot = s;
    p.practice = s == 0;
    p.walkers = {"M1", "M2", "F1", "F2"};
    p.phases = {0.1 * s, 0.25, 1.0 / 3.0, 0.75};
    plan.push_back(p);
  }
  return plan;
}

AttemptRecord make_attempt(int trial, int attempt, bool answered) {
  AttemptRecord a;
  a.trial = trial;
  a.attempt = attempt;
  a.slot = trial - 1;
  a.walkers = {"M1", "M2", "F1", "F2"};
  a.phases = {0.1, 0.2, 1.0 / 3.0, 0.4};
  a.outcome = answered ? Outcome::answered : Outcome::timeout;
  if (answered) {
    a.chosen_1 = "F1";
    a.chosen_2 = "M2";
    a.first_click_s = 0.1 + 1.0 / 7.0;  // not exact in decimal: must come back bit for bit
    a.second_click_s = 1.9;
  }
  a.onset_s = 12.5 + trial;
  a.input_method = "mouse";
  a.responder = "person";
  a.frames_drawn = 600;
  a.frames_dropped = 2;
  a.longest_frame_s = 0.0334;
  return a;
}

// Claims and creates the participant's session.
PgSessionDb new_session(const std::string& url, const std::string& participant, SessionInfo* info_out = nullptr) {
  bool held = false;
  auto db = PgSessionDb::claim(url, participant, held);
  EXPECT_TRUE(db) << db.error().to_string();
  SessionInfo info = make_info(participant);
  EXPECT_TRUE(db->create(info, make_plan(4)));
  if (info_out) *info_out = info;
  return std::move(*db);
}

TEST_F(PgStorage, RecordsReadBackExactlyAsWritten) {
  ASSERT_TRUE(PgSessionDb::prepare(url_));
  SessionInfo info;
  {
    auto w = new_session(url_, "P01", &info);
    ASSERT_TRUE(w.append_attempt(make_attempt(1, 1, false)));
    ASSERT_TRUE(w.append_attempt(make_attempt(1, 2, true)));
    ASSERT_TRUE(w.append_event({1.5, utc_now_iso8601(), "online_ids", R"({"study":"S"})"}));
    ASSERT_TRUE(w.append_event({2.5, utc_now_iso8601(), "server_stop", ""}));
    ASSERT_TRUE(w.set_display("browser", "ANGLE (Mesa)", 1920, 1080, 59.94));
    ASSERT_TRUE(w.set_stimulus_size(R"({"units":"pixels"})"));
    ASSERT_TRUE(w.append_checks({{utc_now_iso8601(), "refresh_rate", "59.9 Hz", 59.9, "Hz", ">= 50", "pass"}}));
    ASSERT_TRUE(w.set_status(SessionStatus::completed, "2026-12-16T10:00:00.000Z"));
  }
  auto r = PgSessionDb::open_read_only(url_);
  ASSERT_TRUE(r) << r.error().to_string();
  EXPECT_EQ(r->schema_version(), latest_pg_schema_version());
  auto s = r->session(info.uuid);
  ASSERT_TRUE(s) << s.error().to_string();
  EXPECT_EQ(s->participant, "P01");
  EXPECT_EQ(s->seed, 1234567890123LL);
  EXPECT_EQ(s->status, SessionStatus::completed);
  EXPECT_EQ(s->ended_at, "2026-12-16T10:00:00.000Z");
  EXPECT_EQ(s->gl_renderer, "ANGLE (Mesa)");
  EXPECT_EQ(s->screen_width, 1920);
  EXPECT_EQ(s->refresh_hz, 59.94);
  EXPECT_EQ(s->participant_index, 3);
  EXPECT_EQ(s->counterbalancing, "latin_square");
  EXPECT_FALSE(s->study_seed.has_value());
  EXPECT_EQ(s->position_rotation, 2);
  EXPECT_EQ(s->responders, std::vector<std::string>{"person"});
  auto plan = r->plan(info.uuid);
  ASSERT_TRUE(plan);
  ASSERT_EQ(plan->size(), 4u);
  EXPECT_TRUE((*plan)[0].practice);
  EXPECT_EQ((*plan)[1].phases[2], 1.0 / 3.0);
  auto att = r->attempts(info.uuid);
  ASSERT_TRUE(att);
  ASSERT_EQ(att->size(), 2u);
  EXPECT_EQ((*att)[0].outcome, Outcome::timeout);
  EXPECT_TRUE((*att)[0].chosen_1.empty());
  EXPECT_FALSE((*att)[0].first_click_s.has_value());
  const AttemptRecord expected = make_attempt(1, 2, true);
  EXPECT_EQ((*att)[1].chosen_1, "F1");
  EXPECT_EQ((*att)[1].first_click_s, expected.first_click_s);  // bit for bit
  EXPECT_EQ((*att)[1].phases[2], 1.0 / 3.0);
  EXPECT_EQ((*att)[1].longest_frame_s, 0.0334);
  auto ev = r->events(info.uuid);
  ASSERT_TRUE(ev);
  ASSERT_EQ(ev->size(), 2u);
  EXPECT_EQ((*ev)[0].kind, "online_ids");  // in the order written
  EXPECT_EQ((*ev)[1].detail, "");
  auto ck = r->checks(info.uuid);
  ASSERT_TRUE(ck);
  ASSERT_EQ(ck->size(), 1u);
  EXPECT_EQ((*ck)[0].value, 59.9);
  EXPECT_EQ(*r->stimulus_size(info.uuid), R"({"units":"pixels"})");
  // The reader cannot write.
  EXPECT_FALSE(r->append_event({0, "", "x", ""}));
}

TEST_F(PgStorage, AnAttemptIsCommittedOnceAndTheSecondCopyRefused) {
  ASSERT_TRUE(PgSessionDb::prepare(url_));
  auto w = new_session(url_, "P01");
  ASSERT_TRUE(w.append_attempt(make_attempt(1, 1, true)));
  EXPECT_FALSE(w.append_attempt(make_attempt(1, 1, true)));
  EXPECT_EQ(w.attempts()->size(), 1u);
}

TEST_F(PgStorage, PrepareIsIdempotentAndSafeFromSeveralServersAtOnce) {
  std::vector<std::thread> t;
  std::vector<int> ok(4, 0);
  for (int i = 0; i < 4; ++i) t.emplace_back([&, i] { ok[size_t(i)] = bool(PgSessionDb::prepare(url_)); });
  for (auto& x : t) x.join();
  for (int v : ok) EXPECT_EQ(v, 1);
  ASSERT_TRUE(PgSessionDb::prepare(url_));
  auto r = PgSessionDb::open_read_only(url_);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->schema_version(), latest_pg_schema_version());
}

TEST_F(PgStorage, OneWriterPerParticipantUntilItsConnectionCloses) {
  ASSERT_TRUE(PgSessionDb::prepare(url_));
  bool held = false;
  {
    auto first = PgSessionDb::claim(url_, "P01", held);
    ASSERT_TRUE(first);
    auto second = PgSessionDb::claim(url_, "P01", held);
    EXPECT_FALSE(second);
    EXPECT_TRUE(held);
    auto other = PgSessionDb::claim(url_, "P02", held);
    EXPECT_TRUE(other);
    EXPECT_FALSE(held);
  }
  auto again = PgSessionDb::claim(url_, "P01", held);
  EXPECT_TRUE(again) << "released when the handle closed";
}

TEST_F(PgStorage, AKilledWriterProcessFreesItsParticipant) {
  ASSERT_TRUE(PgSessionDb::prepare(url_));
  int ready[2];
  ASSERT_EQ(pipe(ready), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    bool h = false;
    auto mine = PgSessionDb::claim(url_, "P01", h);
    const char c = mine ? 'y' : 'n';
    if (write(ready[1], &c, 1) != 1) _exit(1);
    pause();
    _exit(0);
  }
  char c = 0;
  ASSERT_EQ(read(ready[0], &c, 1), 1);
  ASSERT_EQ(c, 'y');
  bool held = false;
  EXPECT_FALSE(PgSessionDb::claim(url_, "P01", held));
  EXPECT_TRUE(held);
  kill(child, SIGKILL);
  waitpid(child, nullptr, 0);
  // The server sees the connection drop and releases the lock.
  bool freed = false;
  for (int i = 0; i < 100 && !freed; ++i) {
    freed = bool(PgSessionDb::claim(url_, "P01", held));
    if (!freed) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  EXPECT_TRUE(freed);
  close(ready[0]);
  close(ready[1]);
}

TEST_F(PgStorage, ParticipantStringsAreParametersNeverSql) {
  ASSERT_TRUE(PgSessionDb::prepare(url_));
  const std::string hostile = "x'); DROP TABLE attempt; --";
  const std::string detail = "\\'\" $1 ; DELETE FROM session; ünïcode \xF0\x9F\x9A\xB6";
  SessionInfo info;
  auto w = new_session(url_, hostile, &info);
  ASSERT_TRUE(w.append_event({0, "", "online_ids", detail}));
  ASSERT_TRUE(w.append_attempt(make_attempt(1, 1, true)));
  auto r = PgSessionDb::open_read_only(url_);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->session(info.uuid)->participant, hostile);
  EXPECT_EQ(r->events(info.uuid)->at(0).detail, detail);
  EXPECT_EQ(r->attempts(info.uuid)->size(), 1u);
}

TEST_F(PgStorage, SessionDbOnTheEngineWritesThroughAndCopiesIntoALabFile) {
  ASSERT_TRUE(PgSessionDb::prepare(url_));
  SessionInfo info;
  auto pg = std::make_unique<PgSessionDb>(new_session(url_, "P07", &info));
  SessionDb db = SessionDb::on_engine(std::move(pg));
  EXPECT_EQ(db.session_uuid(), info.uuid);
  EXPECT_EQ(db.path().find("postgresql://"), 0u);
  ASSERT_TRUE(db.append_attempt(make_attempt(1, 1, true)));
  ASSERT_TRUE(db.append_event({1, "", "end", ""}));
  ASSERT_TRUE(db.set_status(SessionStatus::completed, utc_now_iso8601()));
  EXPECT_EQ(db.session()->status, SessionStatus::completed);

  plm_test::TempDir dir("plm-pg-copy");
  auto reader = PgSessionDb::open_read_only(url_);
  ASSERT_TRUE(reader);
  auto file = SessionDb::create_empty(dir.file("P07.sqlite"));
  ASSERT_TRUE(file);
  ASSERT_TRUE(*file->copy_session_from(*reader, info.uuid));
  EXPECT_FALSE(*file->copy_session_from(*reader, info.uuid)) << "a second copy is skipped";
  auto lab = SessionDb::open_read_only(dir.file("P07.sqlite"));
  ASSERT_TRUE(lab);
  EXPECT_EQ(lab->session()->participant, "P07");
  EXPECT_EQ(lab->session()->participant_index, 3);
  ASSERT_EQ(lab->attempts()->size(), 1u);
  EXPECT_EQ(lab->attempts()->at(0).first_click_s, make_attempt(1, 1, true).first_click_s);
  EXPECT_EQ(lab->events()->size(), 1u);
  EXPECT_EQ(lab->plan()->size(), 4u);
}

TEST_F(PgStorage, BadUrlsUnreachableServersAndMissingSchemaNameTheMaskedUrl) {
  const std::string socket_dir = cluster_->folder();
  // A database that does not exist, with a password in the URL.
  auto e1 = PgSessionDb::open_read_only("postgresql://plm:s3cret@/nosuchdb?host=" + socket_dir + "&port=1");
  ASSERT_FALSE(e1);
  EXPECT_EQ(e1.error().to_string().find("s3cret"), std::string::npos) << e1.error().to_string();
  EXPECT_NE(e1.error().to_string().find("postgresql://plm:***@/nosuchdb"), std::string::npos) << e1.error().to_string();
  EXPECT_NE(e1.error().to_string().find("cannot connect"), std::string::npos);
  // No server behind the socket folder.
  plm_test::TempDir empty("plm-pg-none");
  auto e2 = PgSessionDb::open_read_only("postgresql:///plm?host=" + empty.dir.string() + "&password=hunter2");
  ASSERT_FALSE(e2);
  EXPECT_EQ(e2.error().to_string().find("hunter2"), std::string::npos) << e2.error().to_string();
  EXPECT_NE(e2.error().to_string().find("cannot connect"), std::string::npos);
  // Not a URL libpq can parse.
  auto e3 = PgSessionDb::open_read_only("postgresql://[::1/plm");
  ASSERT_FALSE(e3);
  EXPECT_EQ(e3.error().to_string().find('\n'), std::string::npos);
  // A database without the schema.
  auto e4 = PgSessionDb::open_read_only(url_);
  ASSERT_FALSE(e4);
  EXPECT_NE(e4.error().to_string().find("no plm session tables"), std::string::npos) << e4.error().to_string();
  bool held = false;
  EXPECT_FALSE(PgSessionDb::claim(url_, "P01", held));
}

TEST(PgUrl, PasswordsAreMasked) {
  EXPECT_EQ(mask_password("postgresql://u:pw@h:5432/db"), "postgresql://u:***@h:5432/db");
  EXPECT_EQ(mask_password("postgres://u@h/db?password=x&sslmode=require"), "postgres://u@h/db?password=***&sslmode=require");
  EXPECT_EQ(mask_password("postgresql:///db?host=/run/pg"), "postgresql:///db?host=/run/pg");
  EXPECT_EQ(mask_password("postgresql://u:p@ss@h/db"), "postgresql://u:***@h/db");
  EXPECT_TRUE(is_postgresql_url("postgres://x"));
  EXPECT_FALSE(is_postgresql_url("sessions/"));
}

}  // namespace
