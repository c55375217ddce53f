// Headless simulation speed: the figure is 29 simulated 63-trial
// sessions in under 2 s in total. Run: build-*/tests/experiment/experiment_bench
#include <benchmark/benchmark.h>

#include <filesystem>

#include "experiment/headless_runner.h"
#include "experiment/session_log.h"
#include "experiment/trial_plan.h"

using namespace plm::experiment;

namespace {

const plm::StimulusSet& set21() {
  static plm::StimulusSet s = *plm::open_stimulus_set("default21");
  return s;
}

// One whole session: plan, observer (truth precomputed), scheduler, runner.
void one_session(const std::string& design, long long seed, AttemptSink& sink) {
  StudyConfig c;
  c.design = design;
  auto plan = *make_study_plan(c, set21().ids(), seed);
  ObserverConfig oc;
  oc.timeout_rate = 0.03;
  auto observer = *SimulatedObserver::create(oc, set21(), seed);
  ObserverResponder responder(observer);
  TrialScheduler scheduler(c, std::move(plan), sink);
  HeadlessOptions ho;
  auto s = run_headless(scheduler, responder, ho);
  if (!s.ok() || scheduler.answered() != 63) std::abort();
}

void BM_29Sessions_InMemory(benchmark::State& state, std::string design) {
  set21();
  for (auto _ : state) {
    for (int k = 0; k < 29; ++k) {
      MemoryLog log;
      one_session(design, k + 1, log);
      benchmark::DoNotOptimize(log.attempts.data());
    }
  }
}
BENCHMARK_CAPTURE(BM_29Sessions_InMemory, random, std::string("random"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_29Sessions_InMemory, balanced, std::string("balanced"))->Unit(benchmark::kMillisecond);

// The same into real session databases (WAL, synchronous=FULL: one fsync per
// attempt, so this measures the disk as much as the code).
void BM_29Sessions_SessionDb(benchmark::State& state) {
  set21();
  namespace fs = std::filesystem;
  fs::path dir = fs::temp_directory_path() / ("plm-bench-" + plm::schema::new_uuid());
  fs::create_directories(dir);
  int run = 0;
  for (auto _ : state) {
    for (int k = 0; k < 29; ++k) {
      plm::schema::SessionInfo info;
      info.uuid = plm::schema::new_uuid();
      info.participant = "B" + std::to_string(k);
      info.design = "random";
      info.config_json = "{}";
      info.mode = "headless";
      info.software_version = "bench";
      info.stimulus_set_name = set21().name;
      info.stimulus_set_hash = set21().hash;
      StudyConfig c;
      auto plan = *make_study_plan(c, set21().ids(), k + 1);
      auto created = plm::schema::SessionDb::create((dir / (std::to_string(run++) + ".sqlite")).string(), info, plan);
      if (!created) std::abort();
      plm::schema::SessionDb db = std::move(*created);
      SessionLog log(db, "simulated");
      one_session("random", k + 1, log);
    }
  }
  fs::remove_all(dir);
}
BENCHMARK(BM_29Sessions_SessionDb)->Unit(benchmark::kMillisecond)->Iterations(1);

void BM_BalancedPlan189(benchmark::State& state) {
  StudyConfig c;
  c.design = "balanced";
  long long seed = 0;
  for (auto _ : state) benchmark::DoNotOptimize(make_study_plan(c, set21().ids(), ++seed));
}
BENCHMARK(BM_BalancedPlan189)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
