// Load on loopback (issue 14): 200 simulated participants (the lab's
// observers over HTTP, not browsers) run full 63-trial sessions at once
// against one plm-serve, which is killed with SIGKILL halfway and started
// again. Every acknowledged attempt must be in the record once, every session
// completed; request latencies are printed (p50/p99), not asserted, since
// speed is the benchmark's business (tests/serve/serve_bench.cpp).
//
// The storage is a parameter: `--db` and how to read a participant's attempts
// back, so the same run works on another storage (PostgreSQL) in a few lines.
#include <gtest/gtest.h>

#include <cstdio>
#include <functional>
#include <map>

#include "pg_cluster.h"
#include "schema/pg_session_db.h"

// Last: httplib.h (through the harness) must come after every Eigen header.
#include "serve_harness.h"

namespace {

using namespace serve_test;

const std::string kAdmin = "load-test-admin-token-0123456789";

struct LoadStorage {
  std::string db;  // the --db value
  std::function<std::vector<plm::schema::AttemptRecord>(const std::string& participant)> attempts_of;
};

struct LoadRun {
  int participants = 200;
  int trials = 63;
};

int acknowledged_now(int port) {
  HttpReply p = get(port, "/api/v1/admin/progress", {{"Authorization", "Bearer " + kAdmin}});
  return p.status == 200 ? p.body["trials"]["answered"].get<int>() : -1;
}

void print_latencies(const std::vector<std::unique_ptr<SimulatedParticipant>>& ps, double wall_s) {
  std::vector<double> all, starts;
  int acked = 0, retries = 0;
  for (const auto& p : ps) {
    all.insert(all.end(), p->latencies_ms().begin(), p->latencies_ms().end());
    starts.insert(starts.end(), p->start_latencies_ms().begin(), p->start_latencies_ms().end());
    acked += int(p->acknowledged().size());
    retries += p->retries();
  }
  std::printf("load: %zu participants, %zu requests answered, %d attempts acknowledged in %.1f s (%.0f attempts/s), "
              "%d retries while the server was down; request latency p50 %.1f ms, p99 %.1f ms, max %.1f ms\n",
              ps.size(), all.size(), acked, wall_s, acked / wall_s, retries, quantile(all, 0.5), quantile(all, 0.99),
              quantile(all, 1.0));
  // Starts open files one at a time (200 at the beginning, 200 resumes after the restart).
  std::printf("load: of those, %zu session starts: p50 %.1f ms, p99 %.1f ms\n", starts.size(), quantile(starts, 0.5),
              quantile(starts, 0.99));
}

// Runs the participants to their end screens with one SIGKILL and restart
// once half of all trials are acknowledged; checks the record of each.
void run_load_with_restart(const std::string& dir, const LoadStorage& storage, const LoadRun& run) {
  write_file(dir + "/admin.token", kAdmin + "\n");
  ServerProcess server(dir, {"--stimuli", "default21", "--config", write_study(dir, run.trials), "--db", storage.db,
                             "--admin-token-file", dir + "/admin.token", "--threads", "64",
                             // Every participant is 127.0.0.1 here: the per-address limit must not bite.
                             "--session-rate", "1000000"});
  ASSERT_TRUE(server.start()) << server.stderr_text();
  const int port = server.port();
  std::atomic<int> acked{0};
  std::vector<std::unique_ptr<SimulatedParticipant>> ps;
  for (int i = 0; i < run.participants; ++i) {
    char id[16];
    std::snprintf(id, sizeof id, "LD%03d", i);
    ps.push_back(std::make_unique<SimulatedParticipant>(id, style_observer(1000 + i), port));
    ps.back()->count_acknowledged_in(&acked);
  }
  const auto t0 = std::chrono::steady_clock::now();
  std::atomic<int> completed{0};
  std::vector<std::thread> threads;
  // Completed: the end screen, or (a session whose last answer was committed
  // just before the kill, its reply lost) the restarted server's 409
  // `completed` with the completion code, which the page shows as the end.
  auto ended_completed = [](SimulatedParticipant& q) {
    if (q.run()) return q.end_screen()["status"] == "completed";
    return q.end_screen().value("error", "") == "completed" && q.end_screen().contains("completion");
  };
  for (auto& p : ps) threads.emplace_back([&, q = p.get()] { completed += ended_completed(*q); });

  const int half = run.participants * run.trials / 2;
  const bool reached = proc::poll_until([&] { return acked.load() >= half; }, 300);
  EXPECT_TRUE(reached) << acked.load() << " of " << half << " attempts acknowledged before the kill";
  const int before_kill = acknowledged_now(port);
  EXPECT_EQ(server.kill_now(SIGKILL), 128 + SIGKILL);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_TRUE(server.start()) << server.stderr_text();
  EXPECT_EQ(server.port(), port);
  for (auto& t : threads) t.join();
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  EXPECT_EQ(completed.load(), run.participants);
  int lost = 0, twice = 0, duplicates = 0, incomplete = 0, retried = 0;
  for (int i = 0; i < run.participants; ++i) {
    char id[16];
    std::snprintf(id, sizeof id, "LD%03d", i);
    const auto& p = *ps[size_t(i)];
    const auto rec = storage.attempts_of(id);
    lost += unrecorded(p.acknowledged(), rec);
    twice += recorded_twice(rec);
    duplicates += p.duplicates_seen();
    incomplete += answered_trials(rec) != run.trials;
    retried += p.retries() > 0;
  }
  EXPECT_EQ(lost, 0) << "acknowledged attempts not in the record";
  EXPECT_EQ(twice, 0) << "trial attempts recorded twice";
  EXPECT_EQ(duplicates, 0) << "trial attempts acknowledged twice";
  EXPECT_EQ(incomplete, 0) << "sessions without all their trials";
  // The kill did land mid-run: participants saw the server go away and the
  // progress before the kill was partial.
  EXPECT_GT(retried, run.participants / 2);
  EXPECT_GT(before_kill, 0);
  EXPECT_LT(before_kill, run.participants * run.trials);
  HttpReply prog = get(port, "/api/v1/admin/progress", {{"Authorization", "Bearer " + kAdmin}});
  EXPECT_EQ(prog.body["sessions"]["completed"], run.participants) << prog.body.dump();
  EXPECT_EQ(prog.body["trials"]["answered"], run.participants * run.trials);
  print_latencies(ps, wall_s);
  EXPECT_EQ(server.kill_now(SIGTERM), 0);
}

TEST(ServeLoadTest, TwoHundredParticipantsSurviveAKillNineMidRunOnSqlite) {
  const std::string dir = temp_dir("load200");
  const std::string sessions = dir + "/sessions";
  run_load_with_restart(dir, {sessions, [&](const std::string& p) { return recorded_attempts(sessions + "/" + p + ".sqlite"); }},
                        LoadRun{});
  fs::remove_all(dir);
}

// The same run with every session in one PostgreSQL database (a throw-away
// cluster this test starts; skipped where PostgreSQL is not installed).
TEST(ServeLoadTest, TwoHundredParticipantsSurviveAKillNineMidRunOnPostgresql) {
  plm::test::PgCluster pg;
  if (const std::string why = pg.start(); !why.empty()) GTEST_SKIP() << why;
  const std::string dir = temp_dir("load200pg");
  const std::string url = pg.url();
  // Read back once: participant -> that session's attempts.
  std::map<std::string, std::vector<plm::schema::AttemptRecord>> recorded;
  auto attempts_of = [&](const std::string& participant) {
    if (recorded.empty()) {
      auto db = plm::schema::PgSessionDb::open_read_only(url);
      EXPECT_TRUE(db) << db.error().to_string();
      if (db)
        if (auto uuids = db->session_uuids())
          for (const std::string& u : *uuids)
            if (auto info = db->session(u)) recorded[info->participant] = *db->attempts(u);
    }
    return recorded[participant];
  };
  run_load_with_restart(dir, {url, attempts_of}, LoadRun{});
  fs::remove_all(dir);
}

}  // namespace
