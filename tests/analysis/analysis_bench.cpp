// Speed figures of the analysis (issue 4):
//   BM_AggregateSessions/10000: read and count 10,000 session files of 63 trials
//     (630,000 trials) — target under 10 s and under 1 GiB peak memory.
//   BM_Analyse21Walkers: the full analysis of a 21-walker, 29-participant study
//     with 1,000 bootstrap and 1,000 split-half repeats — target under 1 s.
#include <benchmark/benchmark.h>
#include <sqlite3.h>
#include <sys/resource.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "analysis/difference_matrix.h"
#include "analysis/inclusion.h"
#include "analysis/session_loader.h"
#include "analysis/study_analysis.h"
#include "sim_study.h"

namespace fs = std::filesystem;
namespace pa = plm::analysis;
using namespace plm::analysis::testing;

namespace {

constexpr int kSessions = 10000, kTrials = 63, kTemplates = 20;
bool g_generated = false;  // whether the temp study exists (removed at exit)

double peak_rss_mib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss / 1024.0;
}

// Generates the 10,000 files once. Fast path: a few template sessions are
// written through the schema layer (SessionDb::create + append_attempt), then
// each file is a copy of one with a fresh uuid and participant, rewritten in
// one transaction.
const fs::path& study_dir() {
  static fs::path dir = [] {
    fs::path d = fs::temp_directory_path() / ("plm-analysis-bench-" + plm::schema::new_uuid());
    fs::create_directories(d);
    const Eigen::MatrixXd planted = planted_two_groups(21, 14, 1);
    for (int t = 0; t < kTemplates; ++t) {
      const auto c = simulate_choices(planted, 1, kTrials, 0.1, 77 + t);
      const std::string err = write_session((d / ("template" + std::to_string(t) + ".db")).string(),
                                            session_info("T", 21, 14), c, 10);
      if (!err.empty()) std::fprintf(stderr, "%s\n", err.c_str());
    }
    for (int s = 0; s < kSessions; ++s) {
      const fs::path f = d / "sessions" / ("P" + std::to_string(s) + ".sqlite");
      fs::create_directories(f.parent_path());
      fs::copy_file(d / ("template" + std::to_string(s % kTemplates) + ".db"), f);
      sqlite3* db = nullptr;
      sqlite3_open(f.c_str(), &db);
      const std::string u = plm::schema::new_uuid();
      const std::string sql = "PRAGMA synchronous=OFF; BEGIN; UPDATE session SET uuid='" + u + "', participant='P" +
                              std::to_string(s) + "'; UPDATE plan SET session_uuid='" + u +
                              "'; UPDATE attempt SET session_uuid='" + u + "'; UPDATE event SET session_uuid='" + u +
                              "'; COMMIT;";
      char* msg = nullptr;
      if (sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &msg) != SQLITE_OK) std::fprintf(stderr, "%s\n", msg);
      sqlite3_close(db);
    }
    g_generated = true;
    return d;
  }();
  return dir;
}

// Reads the first range(0) session files (10,000 = the figure).
void BM_AggregateSessions(benchmark::State& state) {
  const fs::path dir = study_dir() / "sessions";
  std::vector<std::string> files;
  for (int s = 0; s < state.range(0); ++s) files.push_back((dir / ("P" + std::to_string(s) + ".sqlite")).string());
  size_t trials = 0;
  for (auto _ : state) {
    auto study = pa::load_study(files);
    if (!study) {
      state.SkipWithError(study.error().to_string().c_str());
      return;
    }
    auto sel = pa::select_trials(*study, {});
    if (!sel) {
      state.SkipWithError(sel.error().to_string().c_str());
      return;
    }
    const pa::PairCounts c = pa::count_pairs(static_cast<int>(study->walkers.size()), sel->choices);
    benchmark::DoNotOptimize(c.shown.sum());
    trials = sel->choices.size();
  }
  state.counters["sessions"] = static_cast<double>(files.size());
  state.counters["trials"] = static_cast<double>(trials);
  state.counters["peak_rss_MiB"] = peak_rss_mib();
}
BENCHMARK(BM_AggregateSessions)->Unit(benchmark::kSecond)->Iterations(1)->Arg(1000)->Arg(kSessions);

void BM_Analyse21Walkers(benchmark::State& state) {
  const Eigen::MatrixXd planted = planted_two_groups(21, 14, 2);
  const auto choices = simulate_choices(planted, 29, 63, 0.1, 5);
  std::vector<std::string> labels(21, "male");
  for (int i = 14; i < 21; ++i) labels[i] = "female";
  pa::AnalysisOptions o;
  o.bootstrap_repeats = 1000;
  o.split_half_repeats = 1000;
  for (auto _ : state) {
    const pa::StudyAnalysis a = pa::analyse(21, 29, choices, labels, o);
    benchmark::DoNotOptimize(a.split_half.r);
  }
}
BENCHMARK(BM_Analyse21Walkers)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  std::error_code ec;
  if (g_generated && std::getenv("PLM_BENCH_KEEP")) std::fprintf(stderr, "kept %s\n", study_dir().c_str());
  else if (g_generated) fs::remove_all(study_dir(), ec);
  return 0;
}
