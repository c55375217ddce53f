// Speed of the runtime metric (Google Benchmark; run by scripts/bench).
//   BM_PairsDouble     the double evaluation (Metric::clip_distance's frame
//                      distances, 100 × 100 samples), 1 thread: the figure before
//   BM_PairsFloat      FrameMetric pose-pair distances (a 2000 × 2000 motion map)
//                      per component and shaping, on 1 and 2 threads
//   BM_PairCall        single FrameMetric::distance calls on random pairs, 1 thread
//   BM_MotionMap10k    the motion map of two 10,000-frame clips, FrameMetric, 2 threads
//   BM_MotionMap10kStimuli  the stimuli module's double map (stimuli/motion_map.h)
//                      on the same clips, and BM_MotionMap10kRootNormalised its
//                      definition through FrameMetric
//   BM_ComponentMap10k the figures' component_map (metric/motion_maps.h), now on
//                      FrameMetric, returning an 800 MB double matrix, and
//                      BM_ComponentMap10kDouble its double loop before
//   BM_ClipDistance    Metric::clip_distance (double) against FrameMetric's, N = 100
//   BM_FrameIndexQuery nearest 10 frames of a 100,000-frame walk database, per
//                      metric, pruned and full scan; counters: frames evaluated
//                      and bounded per query
//   BM_FrameIndexQueryRandom  the same on 100,000 random frames (no structure to prune)
//   BM_FrameIndexQueryK, BM_FrameIndexQuerySize  a query against k and against the database size
//   BM_CoarseSquaredDistances  the coarse bound's kernel over 100,000 rows
//   BM_PairsJoints     pair distances against the joint count
//   BM_FrameIndexBuild building the index of the walk database
// items_per_second counts pose pairs (maps, pairs) or queries.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <map>

#include "metric/coarse_codes.h"
#include "metric/components.h"
#include "metric/frame_index.h"
#include "metric/frame_metric.h"
#include "metric/motion_maps.h"
#include "runtime_fixtures.h"
#include "stimuli/motion_map.h"

namespace {

using plm::Component;
using plm::Shaping;

const Component kComponents[] = {Component::angles, Component::positions, Component::velocities};
const Shaping kShapings[] = {Shaping::squared, Shaping::manhattan, Shaping::sigmoid, Shaping::power};

plm::MetricTerm term(Component c, Shaping s) {
  return {c, s, s == Shaping::power ? 1.5 : 1.0, 1.0, plm::testing::ramp_weights()};
}

// Metric kinds of the map and index benchmarks.
plm::Metric metric_kind(int kind) {
  using plm::testing::metric_of;
  switch (kind) {
    case 0: return metric_of({term(Component::positions, Shaping::squared), term(Component::velocities, Shaping::squared)});
    case 1: return metric_of({term(Component::positions, Shaping::manhattan)});
    case 2:
      return metric_of({term(Component::angles, Shaping::sigmoid), term(Component::positions, Shaping::squared),
                        term(Component::velocities, Shaping::manhattan)});
    case 3: return metric_of({term(Component::angles, Shaping::squared)});
    case 4: return metric_of({term(Component::positions, Shaping::squared)});
    case 5: return metric_of({term(Component::velocities, Shaping::squared)});
    default:
      return metric_of({term(Component::angles, Shaping::squared), term(Component::positions, Shaping::squared),
                        term(Component::velocities, Shaping::squared)});
  }
}
const char* kind_name(int kind) {
  static const char* names[] = {"positions+velocities squared", "positions manhattan", "all three mixed",
                                "angles squared", "positions squared", "velocities squared", "all three squared"};
  return names[kind];
}

// --sse2 on the command line: every benchmark on the portable SSE2 kernels
// (the "before" of the AVX2 kernels on a CPU that has them).
plm::FrameKernels g_kernels = plm::FrameKernels::automatic;

plm::FrameMetric compile(const plm::Metric& m) { return *plm::FrameMetric::from_metric(m, g_kernels); }

// Native frames of procedural walkers (120 Hz, about 130 frames per loop),
// drawn from seeds first_seed, ... until `frames` frames; as a clip, as packed frames and
// as double features.
struct Frames {
  plm::Clip clip;
  plm::FrameFeatures packed;
  plm::WalkerFeatures features;
};

Frames walk_frames(int frames, uint64_t first_seed) {
  Frames out;
  const auto walkers = plm::testing::procedural_walkers(frames / 100 + 2, 120.0, first_seed);
  out.clip.skeleton = walkers[0].loop.skeleton;
  out.clip.frame_rate = walkers[0].loop.frame_rate;
  for (size_t w = 0; w < walkers.size() && out.packed.frames() < frames; ++w) {
    plm::FrameFeatures p = plm::pack_frames(walkers[w]);
    const plm::WalkerFeatures d = plm::testing::native_frames(walkers[w]);
    const int take = std::min(p.frames(), frames - out.packed.frames());
    std::vector<int> idx(take);
    for (int i = 0; i < take; ++i) idx[i] = i;
    out.packed.append(p.subset(idx));
    out.clip.frames.insert(out.clip.frames.end(), walkers[w].loop.frames.begin(), walkers[w].loop.frames.begin() + take);
    out.features.samples += take;
    out.features.rotations.insert(out.features.rotations.end(), d.rotations.begin(), d.rotations.begin() + take);
    out.features.positions.insert(out.features.positions.end(), d.positions.begin(), d.positions.begin() + take);
    out.features.velocities.insert(out.features.velocities.end(), d.velocities.begin(), d.velocities.begin() + take);
  }
  return out;
}

const Frames& clip_a() {
  static const Frames f = walk_frames(10000, 1);
  return f;
}
const Frames& clip_b() {
  static const Frames f = walk_frames(10000, 500);
  return f;
}

void BM_PairsDouble(benchmark::State& state) {
  const Component c = kComponents[state.range(0)];
  const plm::Metric m = plm::testing::metric_of({term(c, Shaping::manhattan)});
  const auto walkers = plm::testing::procedural_walkers(2);
  const plm::WalkerFeatures a = m.prepare(walkers[0]), b = m.prepare(walkers[1]);
  for (auto _ : state) benchmark::DoNotOptimize(m.clip_distance(a, b));
  state.SetItemsProcessed(state.iterations() * 100 * 100);
  state.SetLabel(std::string(to_string(c)) + " manhattan, 1 thread");
}
BENCHMARK(BM_PairsDouble)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);

void BM_PairsFloat(benchmark::State& state) {
  const Component c = kComponents[state.range(0)];
  const Shaping s = kShapings[state.range(1)];
  const int threads = static_cast<int>(state.range(2));
  const plm::FrameMetric fm = compile(plm::testing::metric_of({term(c, s)}));
  const plm::FrameFeatures& a = clip_a().packed;
  const plm::FrameFeatures& b = clip_b().packed;
  const std::vector<int> rows = [] {
    std::vector<int> r(2000);
    for (int i = 0; i < 2000; ++i) r[i] = i;
    return r;
  }();
  const plm::FrameFeatures sa = a.subset(rows), sb = b.subset(rows);
  std::vector<float> out(2000 * 2000);
  for (auto _ : state) {
    benchmark::DoNotOptimize(fm.motion_map(sa, sb, std::span<float>(out), threads).ok());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * 2000 * 2000);
  state.SetLabel(std::string(to_string(c)) + " " + to_string(s) + ", " + std::to_string(threads) + " thread(s)");
}
BENCHMARK(BM_PairsFloat)
    ->ArgsProduct({{0, 1, 2}, {0, 1, 2, 3}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_PairCall(benchmark::State& state) {
  const Component c = kComponents[state.range(0)];
  const plm::FrameMetric fm = compile(plm::testing::metric_of({term(c, Shaping::squared)}));
  const plm::FrameFeatures& a = clip_a().packed;
  const plm::FrameFeatures& b = clip_b().packed;
  plm::Random rng(1);
  std::vector<std::pair<int, int>> pairs(4096);
  for (auto& p : pairs) p = {rng.below(a.frames()), rng.below(b.frames())};
  size_t q = 0;
  for (auto _ : state) {
    const auto [i, j] = pairs[q++ & 4095];
    benchmark::DoNotOptimize(fm.distance(a, i, b, j));
  }
  state.SetItemsProcessed(state.iterations());
  state.SetLabel(std::string(to_string(c)) + " squared, 1 thread");
}
BENCHMARK(BM_PairCall)->DenseRange(0, 2);

void BM_MotionMap10k(benchmark::State& state) {
  const int kind = static_cast<int>(state.range(0));
  const plm::FrameMetric fm = compile(metric_kind(kind));
  const plm::FrameFeatures& a = clip_a().packed;
  const plm::FrameFeatures& b = clip_b().packed;
  std::vector<float> out(static_cast<size_t>(a.frames()) * b.frames());
  for (auto _ : state) {
    benchmark::DoNotOptimize(fm.motion_map(a, b, std::span<float>(out), 2).ok());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(a.frames()) * b.frames());
  state.SetLabel(std::string(kind_name(kind)) + ", 2 threads");
}
BENCHMARK(BM_MotionMap10k)->Arg(4)->Arg(5)->Arg(3)->Arg(0)->Arg(6)->Arg(2)->Unit(benchmark::kSecond)->UseRealTime();

void BM_MotionMap10kRootNormalised(benchmark::State& state) {
  // The stimuli map's definition (mean joint distance of root-normalised
  // positions) through FrameMetric: positions Manhattan, weight 1/#J.
  const plm::Clip& ca = clip_a().clip;
  const plm::Clip& cb = clip_b().clip;
  const int J = ca.skeleton.joint_count();
  auto pack = [&](const Eigen::MatrixXd& P) {
    plm::FrameFeatures f(static_cast<int>(P.cols()), J);
    for (int c = 0; c < P.cols(); ++c)
      for (int k = 0; k < J; ++k) f.set_position(c, k, P(3 * k, c), P(3 * k + 1, c), P(3 * k + 2, c));
    return f;
  };
  const plm::FrameFeatures a = pack(plm::pose_features(ca)), b = pack(plm::pose_features(cb));
  auto fm = plm::FrameMetric::create(J, {{Component::positions, Shaping::manhattan, 1.0, 1.0, std::vector<double>(J, 1.0 / J)}});
  std::vector<float> out(static_cast<size_t>(a.frames()) * b.frames());
  for (auto _ : state) {
    benchmark::DoNotOptimize(fm->motion_map(a, b, std::span<float>(out), 2).ok());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(a.frames()) * b.frames());
  state.SetLabel("FrameMetric, 2 threads");
}
BENCHMARK(BM_MotionMap10kRootNormalised)->Unit(benchmark::kSecond)->UseRealTime();

void BM_MotionMap10kStimuli(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(plm::motion_map(clip_a().clip, clip_b().clip).sum());
  state.SetItemsProcessed(state.iterations() * 10000LL * 10000LL);
  state.SetLabel("stimuli/motion_map.h, double, 1 thread");
}
BENCHMARK(BM_MotionMap10kStimuli)->Unit(benchmark::kSecond)->Iterations(1);

void BM_ComponentMap10k(benchmark::State& state) {
  std::vector<int> joints(21);
  for (int k = 0; k < 21; ++k) joints[k] = k;
  for (auto _ : state)
    benchmark::DoNotOptimize(
        plm::component_map(clip_a().features, clip_b().features, Component::positions, joints).sum());
  state.SetItemsProcessed(state.iterations() * 10000LL * 10000LL);
  state.SetLabel("metric/motion_maps.h component_map, positions: FrameMetric into a double matrix, all cores");
}
BENCHMARK(BM_ComponentMap10k)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

void BM_ComponentMap10kDouble(benchmark::State& state) {
  // component_map as it was before FrameMetric: joint_differences per pair, in double.
  const plm::WalkerFeatures& a = clip_a().features;
  const plm::WalkerFeatures& b = clip_b().features;
  std::vector<double> x(21);
  for (auto _ : state) {
    Eigen::MatrixXd M = Eigen::MatrixXd::Zero(a.samples, b.samples);
    for (int i = 0; i < a.samples; ++i)
      for (int j = 0; j < b.samples; ++j) {
        plm::joint_differences(Component::positions, a, i, b, j, x.data());
        for (int k = 0; k < 21; ++k) M(i, j) += x[k];
      }
    benchmark::DoNotOptimize(M.sum());
  }
  state.SetItemsProcessed(state.iterations() * 10000LL * 10000LL);
  state.SetLabel("component_map before FrameMetric, positions, double, 1 thread");
}
BENCHMARK(BM_ComponentMap10kDouble)->Unit(benchmark::kSecond)->Iterations(1);

void BM_ClipDistance(benchmark::State& state) {
  const bool use_float = state.range(0) == 1;
  const plm::Metric m = metric_kind(2);
  const plm::FrameMetric fm = compile(m);
  const auto walkers = plm::testing::procedural_walkers(2);
  const plm::WalkerFeatures a = m.prepare(walkers[0]), b = m.prepare(walkers[1]);
  const plm::FrameFeatures fa = plm::pack_features(a), fb = plm::pack_features(b);
  for (auto _ : state) {
    if (use_float) benchmark::DoNotOptimize(fm.clip_distance(fa, fb)->distance);
    else benchmark::DoNotOptimize(m.clip_distance(a, b));
  }
  state.SetItemsProcessed(state.iterations());
  state.SetLabel(use_float ? "FrameMetric (float), all three, N = 100" : "Metric (double), all three, N = 100");
}
BENCHMARK(BM_ClipDistance)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// 100,000 native frames of procedural walkers; queries from 20 walkers not in it.
const Frames& database() {
  static const Frames f = walk_frames(100000, 1);
  return f;
}
const plm::FrameFeatures& queries() {
  static const plm::FrameFeatures q = walk_frames(2500, 1000).packed;  // seeds the database does not use
  return q;
}

void run_queries(benchmark::State& state, const plm::FrameIndex& ix, const plm::FrameFeatures& q) {
  plm::FrameQueryStats st;
  double evaluated = 0, bounded = 0, screened = 0, coarse = 0;
  int i = 0;
  for (auto _ : state) {
    auto r = ix.nearest(q, i, 10, &st);
    benchmark::DoNotOptimize(r.ok());
    evaluated += st.evaluated, bounded += st.bounded, screened += st.screened, coarse += st.coarse;
    i = (i + 37) % q.frames();
  }
  state.counters["evaluated"] = benchmark::Counter(evaluated, benchmark::Counter::kAvgIterations);
  state.counters["bounded"] = benchmark::Counter(bounded, benchmark::Counter::kAvgIterations);
  state.counters["screened"] = benchmark::Counter(screened, benchmark::Counter::kAvgIterations);
  state.counters["coarse"] = benchmark::Counter(coarse, benchmark::Counter::kAvgIterations);
  state.SetItemsProcessed(state.iterations());
}

const plm::FrameIndex& walk_index(int kind, bool prune) {
  static std::map<std::pair<int, bool>, plm::FrameIndex> built;
  auto it = built.find({kind, prune});
  if (it == built.end()) {
    plm::FrameIndexOptions o;
    o.prune = prune;
    it = built.emplace(std::pair{kind, prune}, *plm::FrameIndex::build(compile(metric_kind(kind)), database().packed, o)).first;
  }
  return it->second;
}

void BM_FrameIndexQuery(benchmark::State& state) {
  const int kind = static_cast<int>(state.range(0));
  const bool prune = state.range(1) == 1;
  const plm::FrameIndex& ix = walk_index(kind, prune);
  run_queries(state, ix, queries());
  state.SetLabel(std::string(kind_name(kind)) + (prune ? ", pruned" : ", full scan") + ", k = 10, " +
                 std::to_string(ix.size()) + " frames, 1 thread");
}
BENCHMARK(BM_FrameIndexQuery)
    ->ArgsProduct({{0, 4, 1, 3, 6, 2}, {1, 0}})
    ->Unit(benchmark::kMicrosecond);

void BM_FrameIndexQueryRandom(benchmark::State& state) {
  static const plm::FrameFeatures db = plm::pack_features(plm::testing::random_features(100000, 21, 1));
  static const plm::FrameFeatures q = plm::pack_features(plm::testing::random_features(100, 21, 2));
  plm::FrameIndexOptions o;
  o.prune = state.range(0) == 1;
  static std::map<bool, plm::FrameIndex> built;
  if (!built.count(o.prune)) built.emplace(o.prune, *plm::FrameIndex::build(compile(metric_kind(0)), db, o));
  run_queries(state, built.at(o.prune), q);
  state.SetLabel(std::string("positions+velocities squared, random frames, ") + (o.prune ? "pruned" : "full scan") +
                 ", k = 10, 100000 frames, 1 thread");
}
BENCHMARK(BM_FrameIndexQueryRandom)->Arg(1)->Arg(0)->Unit(benchmark::kMicrosecond);

// How a query grows with k and with the database size (positions+velocities squared).
void BM_FrameIndexQueryK(benchmark::State& state) {
  const plm::FrameIndex& ix = walk_index(0, true);
  const int k = static_cast<int>(state.range(0));
  plm::FrameQueryStats st;
  double evaluated = 0;
  int i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(ix.nearest(queries(), i, k, &st).ok());
    evaluated += st.evaluated;
    i = (i + 37) % queries().frames();
  }
  state.counters["evaluated"] = benchmark::Counter(evaluated, benchmark::Counter::kAvgIterations);
  state.SetLabel("positions+velocities squared, pruned, 100000 frames, k = " + std::to_string(k));
}
BENCHMARK(BM_FrameIndexQueryK)->Arg(1)->Arg(10)->Arg(100)->Arg(1000)->Unit(benchmark::kMicrosecond);

void BM_FrameIndexQuerySize(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  std::vector<int> first(n);
  for (int f = 0; f < n; ++f) first[f] = f;
  static std::map<int, plm::FrameIndex> built;
  if (!built.count(n)) built.emplace(n, *plm::FrameIndex::build(compile(metric_kind(0)), database().packed.subset(first)));
  run_queries(state, built.at(n), queries());
  state.SetLabel("positions+velocities squared, pruned, k = 10, " + std::to_string(n) + " frames");
}
BENCHMARK(BM_FrameIndexQuerySize)->Arg(10000)->Arg(30000)->Arg(100000)->Unit(benchmark::kMicrosecond);

// The coarse bound's kernel alone: |c − c'|² of a query row against 100,000
// (or 10,000) code rows of 126 coordinates (positions+velocities of 21 joints), AVX2
// (where the CPU has it) and portable.
void BM_CoarseSquaredDistances(benchmark::State& state) {
  const bool portable = state.range(0) == 1;
  const int stride = plm::coarse::row_bytes(126), n = static_cast<int>(state.range(1));
  std::vector<uint8_t> rows(static_cast<size_t>(n) * stride), q(stride);
  uint32_t x = 1;
  for (auto& c : rows) c = static_cast<uint8_t>((x = x * 1664525u + 1013904223u) >> 24);
  for (auto& c : q) c = static_cast<uint8_t>((x = x * 1664525u + 1013904223u) >> 24);
  for (auto& c : rows) c &= plm::coarse::kLevels;
  for (auto& c : q) c &= plm::coarse::kLevels;
  std::vector<int32_t> norms(n), out(1024);
  for (int f = 0; f < n; ++f) norms[f] = plm::coarse::squared_norm(rows.data() + static_cast<size_t>(f) * stride, stride);
  const int32_t q_norm = plm::coarse::squared_norm(q.data(), stride);
  for (auto _ : state)
    for (int f0 = 0; f0 < n; f0 += 1024) {
      const int m = std::min(1024, n - f0);
      const plm::coarse::CodeRows block{rows.data() + static_cast<size_t>(f0) * stride, norms.data() + f0, stride};
      (portable ? plm::coarse::squared_distances_portable : plm::coarse::squared_distances)(block, m, nullptr, q.data(),
                                                                                           q_norm, out.data());
      benchmark::DoNotOptimize(out.data());
    }
  state.SetItemsProcessed(state.iterations() * n);
  state.SetLabel(std::string(portable ? "portable, " : "AVX2 where available, ") + std::to_string(n) +
                 " rows of 128 bytes");
}
// 10,000 rows stay in cache: the kernel's arithmetic alone.
BENCHMARK(BM_CoarseSquaredDistances)->ArgsProduct({{0, 1}, {100000, 10000}})->Unit(benchmark::kMicrosecond);

// Pair distances against the joint count (random frames, positions squared, every joint weighted).
void BM_PairsJoints(benchmark::State& state) {
  const int J = static_cast<int>(state.range(0));
  auto fm = plm::FrameMetric::create(J, {{Component::positions, Shaping::squared, 1, 1, std::vector<double>(J, 1.0)}});
  const plm::FrameFeatures a = plm::pack_features(plm::testing::random_features(1000, J, 1));
  const plm::FrameFeatures b = plm::pack_features(plm::testing::random_features(1000, J, 2));
  std::vector<float> out(1000 * 1000);
  for (auto _ : state) {
    benchmark::DoNotOptimize(fm->motion_map(a, b, std::span<float>(out), 1).ok());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * 1000 * 1000);
  state.SetLabel(std::to_string(J) + " joints, positions squared, 1 thread");
}
BENCHMARK(BM_PairsJoints)->Arg(8)->Arg(16)->Arg(24)->Arg(32)->Arg(64)->Unit(benchmark::kMillisecond);

void BM_FrameIndexBuild(benchmark::State& state) {
  const plm::FrameMetric fm = compile(metric_kind(static_cast<int>(state.range(0))));
  for (auto _ : state) benchmark::DoNotOptimize(plm::FrameIndex::build(fm, database().packed)->size());
  state.SetLabel(std::string(kind_name(static_cast<int>(state.range(0)))) + ", 100000 frames");
}
BENCHMARK(BM_FrameIndexBuild)->Arg(0)->Arg(2)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  std::vector<char*> args;
  for (int i = 0; i < argc; ++i)
    if (std::string(argv[i]) == "--sse2") g_kernels = plm::FrameKernels::sse2;
    else args.push_back(argv[i]);
  int n = static_cast<int>(args.size());
  benchmark::Initialize(&n, args.data());
  benchmark::AddCustomContext("kernels", g_kernels == plm::FrameKernels::sse2 ? "SSE2 (--sse2)" : "automatic (AVX2 with FMA where present)");
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
