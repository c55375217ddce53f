// Speed of gait-loop construction on real 120 Hz and 30 Hz walks (retargeted onto the mannequin
// beforehand, so only period search, stretch choice, blending and the display frame are timed).
#include <benchmark/benchmark.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "stimuli/bvh_import.h"
#include "stimuli/gait_loop.h"
#include "stimuli/joint_map.h"
#include "stimuli/motion_map.h"
#include "stimuli/retarget.h"

namespace {

// The straight walks of the shared set, by path relative to PLM_MOCAP_DIR.
const char* kWalks[] = {
    "cmu-mb/02_01.bvh", "cmu-mb/02_02.bvh", "cmu-mb/05_01.bvh", "cmu-mb/06_01.bvh", "cmu-mb/07_01.bvh",
    "cmu-mb/07_02.bvh", "cmu-mb/07_04.bvh", "cmu-mb/07_12.bvh", "cmu-mb/08_01.bvh", "cmu-mb/08_02.bvh",
    "cmu-mb/08_04.bvh", "cmu-mb/08_07.bvh", "cmu-daz/10_04.bvh", "cmu-daz/12_01.bvh", "cmu-daz/12_02.bvh",
    "bandai/dataset-1_walk_normal_001.bvh", "bandai/dataset-1_walk_feminine_001.bvh",
    "bandai/dataset-1_walk_masculinity_001.bvh", "bandai/dataset-2_walk_normal_001.bvh",
    "bandai/dataset-2_walk_normal_002.bvh", "bandai/dataset-2_walk_feminine_001.bvh",
    "bandai/dataset-2_walk_masculine_001.bvh"};

bool mannequin_clip(const std::string& rel, plm::Clip& out) {
  const std::string path = std::string(PLM_MOCAP_DIR) + "/" + rel;
  plm::BvhImportOptions o;
  if (rel.rfind("cmu-mb/", 0) == 0) o.first_frame = rel.find("07_12") != std::string::npos ? 2 : 1;
  auto bvh = plm::import_bvh(path, o);
  if (!bvh) return false;
  auto map = plm::detect_joint_map(bvh->clip.skeleton, path);
  if (!map) return false;
  auto clip = plm::retarget_to_mannequin(bvh->clip, *map);
  if (!clip) return false;
  out = std::move(*clip);
  return true;
}

void BM_MakeGaitLoop_Cmu0701(benchmark::State& state) {
  plm::Clip clip;
  if (!mannequin_clip("cmu-mb/07_01.bvh", clip)) return state.SkipWithError("shared mocap folder not found");
  for (auto _ : state) {
    auto loop = plm::make_gait_loop(clip);
    benchmark::DoNotOptimize(loop);
  }
  state.counters["frames"] = clip.frame_count();
}
BENCHMARK(BM_MakeGaitLoop_Cmu0701)->Unit(benchmark::kMillisecond);

void BM_MakeGaitLoop_WalkingSet(benchmark::State& state) {
  std::vector<plm::Clip> clips;
  for (const char* rel : kWalks) {
    plm::Clip c;
    if (mannequin_clip(rel, c)) clips.push_back(std::move(c));
  }
  if (clips.empty()) return state.SkipWithError("shared mocap folder not found");
  for (auto _ : state)
    for (const plm::Clip& c : clips) {
      auto loop = plm::make_gait_loop(c);
      benchmark::DoNotOptimize(loop);
    }
  state.counters["walks"] = static_cast<double>(clips.size());
}
BENCHMARK(BM_MakeGaitLoop_WalkingSet)->Unit(benchmark::kMillisecond);

void BM_MotionMap_Cmu0701(benchmark::State& state) {
  plm::Clip clip;
  if (!mannequin_clip("cmu-mb/07_01.bvh", clip)) return state.SkipWithError("shared mocap folder not found");
  for (auto _ : state) benchmark::DoNotOptimize(plm::motion_map(clip, clip));
}
BENCHMARK(BM_MotionMap_Cmu0701)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
