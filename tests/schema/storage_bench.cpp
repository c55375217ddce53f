// Sustained committed attempts per second into each storage engine: SQLite
// (one file per session, WAL, synchronous=FULL, a checkpoint per write) and
// PostgreSQL (one database, one connection per session, default durable
// commits; a throw-away cluster with fsync on, tests/common/pg_cluster.h).
// Threads = sessions written at once, each by its own writer, as plm-serve
// runs them. Every iteration is one attempt committed before it returns.
#include <benchmark/benchmark.h>

#include <atomic>
#include <filesystem>
#include <memory>
#include <mutex>

#include "pg_cluster.h"
#include "schema/pg_session_db.h"
#include "schema/session_db.h"

namespace {

using namespace plm::schema;
namespace fs = std::filesystem;

SessionInfo info_for(const std::string& participant) {
  SessionInfo i;
  i.uuid = new_uuid();
  i.participant = participant;
  i.seed = 1;
  i.design = "balanced";
  i.config_json = "{}";
  i.mode = "online";
  i.software_version = "bench";
  i.stimulus_set_name = "default21";
  i.stimulus_set_hash = "bench";
  i.walkers_json = "[]";
  return i;
}

std::vector<PlannedScreen> plan_of(int n) {
  std::vector<PlannedScreen> p(static_cast<size_t>(n));
  for (int s = 0; s < n; ++s) {
    p[size_t(s)].slot = s;
    p[size_t(s)].walkers = {"M1", "M2", "F1", "F2"};
    p[size_t(s)].phases = {0.1, 0.2, 0.3, 0.4};
  }
  return p;
}

AttemptRecord attempt(int trial) {
  AttemptRecord a;
  a.trial = trial;
  a.attempt = 1;
  a.slot = trial % 63;
  a.walkers = {"M1", "M2", "F1", "F2"};
  a.phases = {0.1, 0.2, 0.3, 0.4};
  a.chosen_1 = "M1";
  a.chosen_2 = "F1";
  a.onset_s = 3.5 * trial;
  a.first_click_s = 1.25;
  a.second_click_s = 2.5;
  a.input_method = "mouse";
  a.responder = "person";
  a.frames_drawn = 150;
  a.longest_frame_s = 0.017;
  return a;
}

std::atomic<int> participant_counter{0};
std::string next_participant() { return "B" + std::to_string(participant_counter++); }

const fs::path& bench_folder() {
  static const fs::path dir = [] {
    fs::path d = fs::temp_directory_path() / ("plm-storage-bench-" + new_uuid());
    fs::create_directories(d);
    return d;
  }();
  return dir;
}

void BM_CommitAttemptSqlite(benchmark::State& state) {
  const std::string p = next_participant();
  auto db = SessionDb::create((bench_folder() / (p + ".sqlite")).string(), info_for(p), plan_of(63));
  if (!db) {
    state.SkipWithError(db.error().to_string().c_str());
    return;
  }
  int trial = 0;
  for (auto _ : state)
    if (!db->append_attempt(attempt(++trial))) state.SkipWithError("append failed");
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_CommitAttemptSqlite)->Threads(1)->Threads(8)->UseRealTime()->MinTime(3.0);

plm::test::PgCluster& cluster(std::string& why_not) {
  static plm::test::PgCluster pg;
  static std::string why = [] {
    std::string w = pg.start();
    if (w.empty()) {
      auto s = PgSessionDb::prepare(pg.url());
      if (!s) w = s.error().to_string();
    }
    return w;
  }();
  why_not = why;
  return pg;
}

void BM_CommitAttemptPostgres(benchmark::State& state) {
  static std::mutex start_m;
  std::optional<PgSessionDb> db;
  {
    std::lock_guard<std::mutex> g(start_m);
    std::string why;
    auto& pg = cluster(why);
    if (!why.empty()) {
      state.SkipWithError(why.c_str());
      return;
    }
    bool held = false;
    const std::string p = next_participant();
    auto c = PgSessionDb::claim(pg.url(), p, held);
    if (!c || !c->create(info_for(p), plan_of(63))) {
      state.SkipWithError("cannot create a session");
      return;
    }
    db.emplace(std::move(*c));
  }
  int trial = 0;
  for (auto _ : state)
    if (!db->append_attempt(attempt(++trial))) state.SkipWithError("append failed");
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_CommitAttemptPostgres)->Threads(1)->Threads(8)->UseRealTime()->MinTime(3.0);

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  std::error_code ec;
  fs::remove_all(bench_folder(), ec);
  return 0;
}
