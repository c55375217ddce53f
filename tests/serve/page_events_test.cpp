// POST /api/v1/sessions/{token}/events against the real plm-serve: the
// page's pauses become session events with its page-clock times and the
// screen shown; bad bodies are 400 naming the key and store nothing; each
// session's events are bounded (429 beyond the burst).
#include <gtest/gtest.h>

#include <algorithm>

#include "schema/session_db.h"
#include "serve/page_events.h"
// Last: httplib.h (through the harness) must come after every Eigen header.
#include "serve_harness.h"

namespace {

using namespace serve_test;

std::vector<plm::schema::EventRecord> page_events_in(const std::string& db) {
  std::vector<plm::schema::EventRecord> out;
  auto d = plm::schema::SessionDb::open_read_only(db);
  if (!d) return out;
  const auto& kinds = plm::serve::page_event_kinds();
  const auto events = d->events();  // kept: a range-for over *d->events() would dangle
  if (!events) return out;
  for (const auto& e : *events)
    if (std::find(kinds.begin(), kinds.end(), e.kind) != kinds.end()) out.push_back(e);
  return out;
}

TEST(ServePageEvents, PausesAreRecordedWithPageTimesBadOnesRefusedAndTheRateBounded) {
  const std::string dir = temp_dir("page-events");
  ServerProcess server(dir, {"--config", write_study(dir, 4), "--db", dir + "/sessions"});
  ASSERT_TRUE(server.start()) << server.stderr_text();
  const int port = server.port();
  const HttpReply s = post(port, "/api/v1/sessions", {{"participant", "E1"}});
  ASSERT_EQ(s.status, 201) << s.body.dump();
  const std::string events = "/api/v1/sessions/" + s.body["token"].get<std::string>() + "/events";

  const HttpReply ok = post(port, events, {{"kind", "focus_lost"}, {"t_ms", 1234.5}});
  ASSERT_EQ(ok.status, 200) << ok.body.dump();
  EXPECT_EQ(ok.body["kind"], "focus_lost");

  // Refused, naming the key, and nothing stored.
  const std::vector<std::pair<nlohmann::json, std::string>> bad{
      {{{"kind", "nap"}, {"t_ms", 1.0}}, "kind"},
      {{{"kind", 3}, {"t_ms", 1.0}}, "kind"},
      {{{"kind", "page_hidden"}}, "t_ms"},
      {{{"kind", "page_hidden"}, {"t_ms", -1.0}}, "t_ms"},
      {{{"kind", "page_hidden"}, {"t_ms", "soon"}}, "t_ms"},
      {{{"kind", "page_hidden"}, {"t_ms", 1e12}}, "t_ms"},
      {{{"kind", "page_hidden"}, {"t_ms", 1.0}, {"screen", "trial"}}, "screen"},
  };
  for (const auto& [body, key] : bad) {
    const HttpReply r = post(port, events, body);
    EXPECT_EQ(r.status, 400) << body.dump();
    EXPECT_NE(r.body["message"].get<std::string>().find(key), std::string::npos) << r.body.dump();
  }
  auto c = client(port);
  EXPECT_EQ(to_reply(c.Post(events.c_str(), "{\"kind\": \"focus_lost\", \"t_ms\": 1}", "text/plain")).status, 415);
  EXPECT_EQ(post(port, "/api/v1/sessions/" + std::string(64, 'a') + "/events", {{"kind", "focus_lost"}, {"t_ms", 1.0}})
                .status,
            404);

  const auto first = page_events_in(dir + "/sessions/E1.sqlite");
  ASSERT_EQ(first.size(), 1u);
  EXPECT_EQ(first[0].kind, "focus_lost");
  const nlohmann::json detail = nlohmann::json::parse(first[0].detail);
  EXPECT_DOUBLE_EQ(detail["t_ms"].get<double>(), 1234.5);
  EXPECT_EQ(detail["screen_id"].get<std::string>().rfind("instructions-", 0), 0u) << first[0].detail;

  // A page toggling without end: the burst is recorded, then 429.
  int accepted = 1, refused = 0;
  for (int i = 0; i < plm::serve::kPageEventBurst + 10; ++i) {
    const int st = post(port, events, {{"kind", i % 2 ? "page_visible" : "page_hidden"}, {"t_ms", 2000.0 + i}}).status;
    accepted += st == 200;
    refused += st == 429;
  }
  EXPECT_GE(refused, 8);
  // The bucket refills one event per kPageEventRefillS: at most one more in the few seconds this takes.
  EXPECT_GE(accepted, plm::serve::kPageEventBurst);
  EXPECT_LE(accepted, plm::serve::kPageEventBurst + 2);
  EXPECT_EQ(int(page_events_in(dir + "/sessions/E1.sqlite").size()), accepted);
  server.kill_now(SIGTERM);
  fs::remove_all(dir);
}

}  // namespace
