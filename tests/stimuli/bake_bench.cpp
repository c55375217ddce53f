// Speed of baking stimulus sets: the built-in procedural set default21
// (target < 1 s) and the project's shared-walks manifest of real BVH takes,
// from file to looping walkers on the mannequin (target < 5 s).
#include <benchmark/benchmark.h>

#include <filesystem>

#include "stimuli/bake.h"
#include "stimuli/procedural_walker.h"

namespace {

void BM_BakeDefault21(benchmark::State& state) {
  for (auto _ : state) {
    auto set = plm::builtin_stimulus_set("default21");
    if (!set) state.SkipWithError(set.error().to_string().c_str());
    benchmark::DoNotOptimize(set);
  }
}
BENCHMARK(BM_BakeDefault21)->Unit(benchmark::kMillisecond);

void BM_BakeSharedWalks(benchmark::State& state) {
  auto manifest = plm::load_manifest(PLM_SOURCE_DIR "/stimuli/manifests/shared-walks.json");
  if (!manifest) {
    state.SkipWithError(manifest.error().to_string().c_str());
    return;
  }
  if (!std::filesystem::exists(manifest->walkers.front().path)) {
    state.SkipWithError("shared mocap folder not found beside the checkout");
    return;
  }
  for (auto _ : state) {
    auto set = plm::bake_manifest(*manifest);
    if (!set) {
      state.SkipWithError(set.error().to_string().c_str());
      break;
    }
    benchmark::DoNotOptimize(set);
  }
  state.counters["walkers"] = double(manifest->walkers.size());
}
BENCHMARK(BM_BakeSharedWalks)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
