// plm-serve's figures (issue 14), against the real server on loopback driven
// by the lab's simulated observers over HTTP (scripts/bench runs it):
//   BM_AttemptsPerSecond/N   N participants answering flat out, no think time:
//                            acknowledged attempts per second into SQLite
//                            (each one committed and fsync'ed before its reply).
//   BM_ParticipantsAtPace/N  N participants in their sessions (started first,
//                            not timed: `starts_per_s`), then answering at a
//                            person's pace (one trial every ~4 s: fixation and
//                            response time), spread over one such period:
//                            request latency p50/p99 of those requests;
//                            `held` is N when p99 <= 50 ms, else 0.
// Wall-clock times (manual time); the server start is not counted.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <mutex>
#include <random>

// Last: httplib.h (through the harness) must come after every Eigen header.
#include "serve_harness.h"

namespace {

using namespace serve_test;

constexpr int kPaceMs = 4000;  // one trial: 1 s fixation + a ~3 s answer

struct Server {
  std::string dir;
  std::unique_ptr<ServerProcess> process;
  explicit Server(const std::string& name) : dir(temp_dir("bench-" + name)) {
    process = std::make_unique<ServerProcess>(
        dir, std::vector<std::string>{"--stimuli", "default21", "--config", write_study(dir), "--db", dir + "/sessions",
                                      "--threads", "64", "--session-rate", "0"});
    if (!process->start()) std::fprintf(stderr, "serve_bench: plm-serve did not start: %s\n", process->stderr_text().c_str());
  }
  ~Server() {
    process.reset();
    fs::remove_all(dir);
  }
};

std::vector<double> latencies(const std::vector<std::unique_ptr<SimulatedParticipant>>& ps) {
  std::vector<double> all;
  for (const auto& p : ps) all.insert(all.end(), p->latencies_ms().begin(), p->latencies_ms().end());
  return all;
}

std::vector<std::unique_ptr<SimulatedParticipant>> participants(int n, const std::string& prefix, const int& port) {
  std::vector<std::unique_ptr<SimulatedParticipant>> ps;
  for (int i = 0; i < n; ++i)
    ps.push_back(std::make_unique<SimulatedParticipant>(prefix + std::to_string(i), style_observer(7000 + i), port));
  return ps;
}

void BM_AttemptsPerSecond(benchmark::State& state) {
  const int n = int(state.range(0));
  for (auto _ : state) {
    Server server("aps");
    const int port = server.process->port();
    auto ps = participants(n, "A", port);
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<std::thread> threads;
    std::atomic<int> failed{0};
    for (auto& p : ps) threads.emplace_back([&, q = p.get()] { failed += !q->run(); });
    for (auto& t : threads) t.join();
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    state.SetIterationTime(wall);
    int acked = 0;
    for (const auto& p : ps) acked += int(p->acknowledged().size());
    const auto all = latencies(ps);
    state.counters["attempts_per_s"] = acked / wall;
    state.counters["p50_ms"] = quantile(all, 0.5);
    state.counters["p99_ms"] = quantile(all, 0.99);
    if (failed) state.SkipWithError("a participant did not finish");
  }
}

// Runs fn(participant) on a thread per participant; the wall seconds it took.
template <class F>
double on_threads(std::vector<std::unique_ptr<SimulatedParticipant>>& ps, F fn) {
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::thread> threads;
  for (auto& p : ps) threads.emplace_back([&, q = p.get()] { fn(*q); });
  for (auto& t : threads) t.join();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void BM_ParticipantsAtPace(benchmark::State& state) {
  const int n = int(state.range(0));
  constexpr int kTrialsEach = 3;
  for (auto _ : state) {
    Server server("pace");
    const int port = server.process->port();
    auto ps = participants(n, "P", port);
    // Not timed: everyone starts a session and reaches the first trial (the
    // starts, each participant opening their own file, have their own figure).
    std::atomic<int> failed{0};
    const double start_s = on_threads(ps, [&](SimulatedParticipant& p) { failed += !p.run(0); });
    std::vector<size_t> before;
    for (const auto& p : ps) before.push_back(p->latencies_ms().size());
    // Timed: kTrialsEach trials each at a person's pace, the participants' trials spread over one period.
    std::mt19937 rng(42);
    std::uniform_int_distribution<int> offset(0, kPaceMs);
    std::vector<int> start_ms;
    for (int i = 0; i < n; ++i) start_ms.push_back(offset(rng));
    int next = 0;
    std::mutex m;
    const double wall = on_threads(ps, [&](SimulatedParticipant& p) {
      int wait = 0;
      {
        std::lock_guard<std::mutex> g(m);
        wait = start_ms[size_t(next++)];
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(wait));
      p.set_pause_ms(kPaceMs);
      failed += !p.run(kTrialsEach);
    });
    state.SetIterationTime(wall);
    std::vector<double> paced;
    for (size_t i = 0; i < ps.size(); ++i)
      paced.insert(paced.end(), ps[i]->latencies_ms().begin() + long(before[i]), ps[i]->latencies_ms().end());
    const double p99 = quantile(paced, 0.99);
    state.counters["starts_per_s"] = n / start_s;
    state.counters["requests"] = double(paced.size());
    state.counters["p50_ms"] = quantile(paced, 0.5);
    state.counters["p99_ms"] = p99;
    state.counters["held"] = p99 <= 50.0 ? n : 0;
    if (failed) state.SkipWithError("a participant did not finish");
  }
}

BENCHMARK(BM_AttemptsPerSecond)->Arg(1)->Arg(8)->Arg(32)->Iterations(1)->UseManualTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ParticipantsAtPace)
    ->Arg(100)->Arg(200)->Arg(400)->Arg(800)->Arg(1600)
    ->Iterations(1)->UseManualTime()->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
