// BVH parsing speed on the shared real files (issue figure: >= 50 MB/s).
// All 30 files are read into memory first, so only parsing is timed.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "stimuli/bvh_import.h"
#include "stimuli/joint_map.h"
#include "stimuli/retarget.h"

namespace {

struct File {
  std::string name, text;
};

const std::vector<File>& files() {
  static const std::vector<File> all = [] {
    std::vector<File> out;
    const std::filesystem::path dir = PLM_MOCAP_DIR;
    if (!std::filesystem::exists(dir)) return out;
    for (const auto& e : std::filesystem::recursive_directory_iterator(dir)) {
      if (e.path().extension() != ".bvh") continue;
      std::ifstream in(e.path(), std::ios::binary);
      std::ostringstream ss;
      ss << in.rdbuf();
      out.push_back({e.path().string(), ss.str()});
    }
    return out;
  }();
  return all;
}

void BM_ParseAllMocap(benchmark::State& state) {
  const auto& fs = files();
  if (fs.empty()) {
    state.SkipWithError("shared mocap folder absent");
    return;
  }
  size_t bytes = 0;
  for (const File& f : fs) bytes += f.text.size();
  for (auto _ : state) {
    for (const File& f : fs) {
      auto r = plm::parse_bvh(f.text, f.name);
      if (!r.ok()) state.SkipWithError(r.error().to_string().c_str());
      benchmark::DoNotOptimize(r);
    }
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * bytes));
  state.counters["files"] = static_cast<double>(fs.size());
}
BENCHMARK(BM_ParseAllMocap)->Unit(benchmark::kMillisecond);

void BM_RetargetAllMocap(benchmark::State& state) {
  const auto& fs = files();
  if (fs.empty()) {
    state.SkipWithError("shared mocap folder absent");
    return;
  }
  std::vector<std::pair<plm::Clip, plm::JointMap>> clips;
  size_t frames = 0;
  for (const File& f : fs) {
    auto r = plm::parse_bvh(f.text, f.name);
    if (!r.ok()) continue;
    auto m = plm::detect_joint_map(r->clip.skeleton, f.name);
    if (!m.ok()) continue;  // fairmotion's synthetic chain has no legs
    frames += r->clip.frames.size();
    clips.emplace_back(std::move(r->clip), *m);
  }
  for (auto _ : state)
    for (const auto& [clip, map] : clips) benchmark::DoNotOptimize(plm::retarget_to_mannequin(clip, map));
  state.counters["frames/s"] =
      benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_RetargetAllMocap)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
