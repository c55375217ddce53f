// Headless simulation speed: the figure is 29 simulated 63-trial
// sessions in under 2 s in total. Run: build-*/tests/experiment/experiment_bench
#include <benchmark/benchmark.h>

#include <spawn.h>
#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>  // environ

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "experiment/headless_runner.h"
#include "experiment/session_log.h"
#include "experiment/trial_plan.h"
#include "stimuli/procedural_walker.h"
#include "stimuli/stimulus_set.h"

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


// 29 separate plm-experiment processes, one whole headless 63-trial session
// each into its own database, one after another as a lab's pilot script runs
// them. The argument is what --stimuli names: the built-in set, or the same
// set written as a version-2 (packed frames) or version-1 (number arrays) file.
// Goals: the file <= 2 s, the built-in set <= 1 s for all 29. The databases
// go to /dev/shm when it exists (or $PLM_BENCH_DIR): with one fsync per
// attempt, a disk would measure itself. children_cpu_s is the 29 processes'
// CPU time, which a loaded machine does not inflate as it does the wall time.
void BM_29Processes(benchmark::State& state, std::string stimuli) {
  namespace fs = std::filesystem;
  fs::path base = fs::temp_directory_path();
  if (const char* d = std::getenv("PLM_BENCH_DIR")) base = d;
  else if (fs::is_directory("/dev/shm")) base = "/dev/shm";
  const fs::path dir = base / ("plm-bench-proc-" + plm::schema::new_uuid());
  fs::create_directories(dir);
  std::string set_arg = "default21";
  if (stimuli != "builtin") {
    set_arg = (dir / ("set-" + stimuli + ".json")).string();
    if (!plm::save_stimulus_set(set21(), set_arg, stimuli == "v1" ? 1 : 2).ok()) std::abort();
    state.counters["set_MB"] = static_cast<double>(fs::file_size(set_arg)) / 1e6;
  }
  const std::string tool = PLM_BINARY_DIR "/experiment/plm-experiment";
  const std::string observer = PLM_SOURCE_DIR "/experiment/observers/default21-style-observer.json";
  int run = 0;
  auto children_cpu = [] {
    rusage u{};
    getrusage(RUSAGE_CHILDREN, &u);
    return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
  };
  const double cpu0 = children_cpu();
  for (auto _ : state) {
    for (int k = 0; k < 29; ++k) {
      const std::string db = (dir / ("s" + std::to_string(run++) + ".sqlite")).string();
      std::vector<std::string> args = {tool, "--participant", "P" + std::to_string(k), "--db", db, "--headless",
                                       "--simulate", observer, "--seed", std::to_string(k + 1), "--stimuli", set_arg};
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      pid_t pid;
      // The sessions' progress lines go to /dev/null, not into the table.
      posix_spawn_file_actions_t quiet;
      posix_spawn_file_actions_init(&quiet);
      posix_spawn_file_actions_addopen(&quiet, 1, "/dev/null", O_WRONLY, 0);
      const int rc = posix_spawn(&pid, tool.c_str(), &quiet, nullptr, argv.data(), environ);
      posix_spawn_file_actions_destroy(&quiet);
      if (rc != 0) std::abort();
      int status = 0;
      waitpid(pid, &status, 0);
      if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) std::abort();
    }
  }
  state.counters["children_cpu_s"] = (children_cpu() - cpu0) / static_cast<double>(state.iterations());
  fs::remove_all(dir);
}
BENCHMARK_CAPTURE(BM_29Processes, builtin, std::string("builtin"))->Unit(benchmark::kMillisecond)->Iterations(1)->UseRealTime();
BENCHMARK_CAPTURE(BM_29Processes, set_file_v2, std::string("v2"))->Unit(benchmark::kMillisecond)->Iterations(1)->UseRealTime();
BENCHMARK_CAPTURE(BM_29Processes, set_file_v1, std::string("v1"))->Unit(benchmark::kMillisecond)->Iterations(1)->UseRealTime();

BENCHMARK_MAIN();
