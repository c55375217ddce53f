// The float frame metric against the double-precision evaluation (Metric,
// joint_differences, term_distance) for every component and shaping, on random
// frames and on walkers; motion maps against pair distances and against the
// stimuli module's motion map; the clip distance against Metric's.
#include "metric/frame_metric.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "metric/components.h"
#include "runtime_fixtures.h"
#include "stimuli/motion_map.h"

namespace {

using plm::Component;
using plm::Shaping;

constexpr Component kComponents[] = {Component::angles, Component::positions, Component::velocities};
constexpr Shaping kShapings[] = {Shaping::squared, Shaping::manhattan, Shaping::sigmoid, Shaping::power};

plm::MetricTerm term(Component c, Shaping s) {
  // Non-trivial n and scale, so the folding of the scale into the weights is exercised.
  return {c, s, s == Shaping::power ? 1.7 : 1.0, c == Component::velocities ? 1.3 : 0.8, plm::testing::ramp_weights()};
}

plm::FrameMetric compile(const plm::Metric& m, plm::FrameKernels kernels = plm::FrameKernels::automatic) {
  auto fm = plm::FrameMetric::from_metric(m, kernels);
  EXPECT_TRUE(fm.ok()) << fm.error().to_string();
  return *fm;
}

// Largest |float − double| / double over the given pairs.
double max_relative_error(const plm::Metric& m, const plm::WalkerFeatures& a, const plm::WalkerFeatures& b,
                          const std::vector<std::pair<int, int>>& pairs,
                          plm::FrameKernels kernels = plm::FrameKernels::automatic) {
  const plm::FrameMetric fm = compile(m, kernels);
  const plm::FrameFeatures fa = plm::pack_features(a), fb = plm::pack_features(b);
  double worst = 0;
  for (auto [i, j] : pairs) {
    const double ref = plm::testing::reference_distance(m, a, i, b, j);
    const double got = fm.distance(fa, i, fb, j);
    worst = std::max(worst, std::abs(got - ref) / ref);
  }
  return worst;
}

std::vector<std::pair<int, int>> random_pairs(int n, int count, uint64_t seed) {
  plm::Random rng(seed);
  std::vector<std::pair<int, int>> p;
  for (int q = 0; q < count; ++q) p.emplace_back(rng.below(n), rng.below(n));
  return p;
}

// Both kernel sets: the CPU's fastest (AVX2 with FMA here) and the portable SSE2 one.
TEST(FrameMetric, MatchesTheDoubleEvaluationOnRandomFrames) {
  const plm::WalkerFeatures a = plm::testing::random_features(64, 21, 1), b = plm::testing::random_features(64, 21, 2);
  const auto pairs = random_pairs(64, 300, 9);
  for (plm::FrameKernels k : {plm::FrameKernels::automatic, plm::FrameKernels::sse2})
    for (Component c : kComponents)
      for (Shaping s : kShapings) {
        const double e = max_relative_error(plm::testing::metric_of({term(c, s)}), a, b, pairs, k);
        EXPECT_LT(e, 1e-5) << to_string(c) << " " << to_string(s) << (k == plm::FrameKernels::sse2 ? " sse2" : "");
      }
}

TEST(FrameMetric, AvxKernelsRunWhereTheCpuHasThemForEveryShaping) {
#if defined(__x86_64__)
  const bool cpu = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
#else
  const bool cpu = false;
#endif
  for (Component c : kComponents)
    for (Shaping s : kShapings) {
      const plm::Metric m = plm::testing::metric_of({term(c, s)});
      EXPECT_EQ(compile(m).uses_avx2(), cpu) << to_string(c) << " " << to_string(s);
      EXPECT_FALSE(compile(m, plm::FrameKernels::sse2).uses_avx2()) << to_string(c) << " " << to_string(s);
    }
  if (!cpu) GTEST_SKIP() << "this CPU has no AVX2 with FMA: only the SSE2 kernels were checked";
}

// The two kernel sets agree pair by pair on walkers, all three components
// in one metric, and power shaping on each (another summation order and FMA
// rounding: float digits only).
TEST(FrameMetric, AvxAndSseKernelsAgreeOnWalkers) {
  const auto walkers = plm::testing::procedural_walkers(2);
  const plm::Metric mixed = plm::testing::metric_of(
      {term(Component::angles, Shaping::sigmoid), term(Component::positions, Shaping::squared),
       term(Component::velocities, Shaping::manhattan)});
  const plm::Metric power = plm::testing::metric_of(
      {term(Component::angles, Shaping::power), term(Component::positions, Shaping::power),
       term(Component::velocities, Shaping::power)});
  for (const plm::Metric* m : {&mixed, &power}) {
    const plm::FrameFeatures a = plm::pack_features(m->prepare(walkers[0])), b = plm::pack_features(m->prepare(walkers[1]));
    const auto fast = compile(*m).motion_map(a, b), portable = compile(*m, plm::FrameKernels::sse2).motion_map(a, b);
    ASSERT_TRUE(fast.ok() && portable.ok());
    double worst = 0;
    for (size_t q = 0; q < fast->size(); ++q)
      worst = std::max(worst, std::abs(double((*fast)[q]) - (*portable)[q]) / std::max(1e-12, double((*portable)[q])));
    EXPECT_LT(worst, 2e-6) << (m == &power ? "power" : "mixed");
  }
}

TEST(FrameMetric, MatchesTheDoubleEvaluationOnWalkers) {
  const auto walkers = plm::testing::procedural_walkers(2);
  const plm::WalkerFeatures a = plm::compute_features(walkers[0], 100), b = plm::compute_features(walkers[1], 100);
  std::vector<std::pair<int, int>> all;
  for (int i = 0; i < 100; i += 3)
    for (int j = 0; j < 100; j += 3) all.emplace_back(i, j);
  for (Component c : kComponents)
    for (Shaping s : kShapings) {
      const double e = max_relative_error(plm::testing::metric_of({term(c, s)}), a, b, all);
      EXPECT_LT(e, 1e-5) << to_string(c) << " " << to_string(s);
    }
  // The "all three" cells: one term per component, summed.
  for (Shaping s : kShapings) {
    const plm::Metric m = plm::testing::metric_of({term(Component::angles, s), term(Component::positions, s),
                                                   term(Component::velocities, s)});
    EXPECT_LT(max_relative_error(m, a, b, all), 1e-5) << to_string(s);
  }
}

TEST(FrameMetric, NearbyFramesOfOneWalkerKeepTheFloatInputRounding) {
  // Adjacent samples differ by little; the float error then is the rounding
  // of the inputs (about 1e-7 of their magnitude), which this bounds.
  const auto walkers = plm::testing::procedural_walkers(1);
  const plm::WalkerFeatures a = plm::compute_features(walkers[0], 100);
  const plm::FrameFeatures fa = plm::pack_features(a);
  for (Component c : kComponents) {
    const plm::Metric m = plm::testing::metric_of({term(c, Shaping::manhattan)});
    const plm::FrameMetric fm = compile(m);
    double total_weight = 0;
    for (double w : fm.terms()[0].joint_weights) total_weight += w;
    for (int i = 0; i + 1 < 100; ++i) {
      const double ref = plm::testing::reference_distance(m, a, i, a, i + 1);
      // Manhattan: per-joint absolute errors add up with the weights (scale 0.8 or 1.3).
      const double magnitude = c == Component::velocities ? 4.0 : 1.0;
      EXPECT_NEAR(fm.distance(fa, i, fa, i + 1), ref, 1e-5 * ref + 1e-6 * magnitude * total_weight)
          << to_string(c) << " " << i;
    }
  }
}

TEST(FrameMetric, DistanceOfAFrameToItselfIsExactlyZero) {
  const plm::WalkerFeatures a = plm::testing::random_features(8, 21, 4);
  const plm::FrameFeatures fa = plm::pack_features(a);
  for (Component c : kComponents)
    for (Shaping s : kShapings) {
      const plm::FrameMetric fm = compile(plm::testing::metric_of({term(c, s)}));
      for (int i = 0; i < 8; ++i) EXPECT_EQ(fm.distance(fa, i, fa, i), 0.0f) << to_string(c) << " " << to_string(s);
    }
}

TEST(FrameMetric, JointWeightsAreTheGroupWeights) {
  const plm::FrameMetric fm = compile(plm::testing::metric_of({term(Component::positions, Shaping::squared)}));
  const auto& w = fm.terms()[0].joint_weights;
  ASSERT_EQ(w.size(), 21u);
  const auto& groups = plm::mannequin_weight_groups();
  for (int g = 0; g < groups.group_count(); ++g)
    for (int k : groups.joints[g]) EXPECT_DOUBLE_EQ(w[k], 0.2 * (g + 1)) << groups.names[g];
  EXPECT_EQ(w[plm::mannequin_joint::spine], 0.0);  // in no group
  EXPECT_EQ(w[plm::mannequin_joint::forearm_l], w[plm::mannequin_joint::forearm_r]);
}

TEST(FrameMetric, MotionMapHoldsEveryPairDistanceOnAnyNumberOfThreads) {
  const plm::WalkerFeatures a = plm::testing::random_features(37, 21, 5), b = plm::testing::random_features(300, 21, 6);
  const plm::FrameFeatures fa = plm::pack_features(a), fb = plm::pack_features(b);
  const plm::FrameMetric fm = compile(plm::testing::metric_of(
      {term(Component::angles, Shaping::sigmoid), term(Component::positions, Shaping::squared),
       term(Component::velocities, Shaping::manhattan)}));
  auto one = fm.motion_map(fa, fb, 1), two = fm.motion_map(fa, fb, 2);
  ASSERT_TRUE(one.ok() && two.ok());
  ASSERT_EQ(one->size(), 37u * 300u);
  EXPECT_EQ(*one, *two);
  // The map computes on the 16 weighted joints (2 chunks, not 3): the same
  // sums in another order.
  EXPECT_EQ(fm.weighted_joints().size(), 16u);
  for (int i = 0; i < 37; ++i)
    for (int j = 0; j < 300; j += 7) {
      const float d = fm.distance(fa, i, fb, j);
      EXPECT_NEAR((*one)[i * 300 + j], d, 1e-6 * d) << i << " " << j;
    }
  std::vector<float> row(300);
  ASSERT_TRUE(fm.distances(fa, 3, fb, 0, 300, row.data()));
  for (int j = 0; j < 300; ++j) EXPECT_NEAR(row[j], (*one)[3 * 300 + j], 1e-6 * row[j]) << j;
}

TEST(FrameMetric, MotionMapOfAMetricWeightingEveryJointIsBitwiseThePairDistances) {
  const plm::FrameFeatures fa = plm::pack_features(plm::testing::random_features(20, 21, 7));
  auto fm = plm::FrameMetric::create(21, {{Component::angles, Shaping::manhattan, 1, 1, std::vector<double>(21, 0.5)}});
  ASSERT_TRUE(fm.ok());
  EXPECT_EQ(fm->weighted_joints().size(), 21u);
  auto map = fm->motion_map(fa, fa, 2);
  ASSERT_TRUE(map.ok());
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 20; ++j) EXPECT_EQ((*map)[i * 20 + j], fm->distance(fa, i, fa, j));
}

TEST(FrameMetric, ReproducesTheStimuliMotionMap) {
  // stimuli/motion_map.h: the mean over joints of the distance of root-normalised
  // positions = a positions-Manhattan term with weight 1/#J on every joint.
  const auto walkers = plm::testing::procedural_walkers(2);
  const plm::Clip& a = walkers[0].loop;
  const plm::Clip& b = walkers[1].loop;
  const int J = a.skeleton.joint_count();
  auto pack = [&](const Eigen::MatrixXd& P) {
    plm::FrameFeatures f(static_cast<int>(P.cols()), J);
    for (int c = 0; c < P.cols(); ++c)
      for (int k = 0; k < J; ++k) f.set_position(c, k, P(3 * k, c), P(3 * k + 1, c), P(3 * k + 2, c));
    return f;
  };
  const plm::FrameFeatures fa = pack(plm::pose_features(a)), fb = pack(plm::pose_features(b));
  auto fm = plm::FrameMetric::create(J, {{Component::positions, Shaping::manhattan, 1.0, 1.0, std::vector<double>(J, 1.0 / J)}});
  ASSERT_TRUE(fm.ok());
  auto map = fm->motion_map(fa, fb, 2);
  ASSERT_TRUE(map.ok());
  const Eigen::MatrixXd ref = plm::motion_map(a, b);
  double worst = 0;
  for (int i = 0; i < ref.rows(); ++i)
    for (int j = 0; j < ref.cols(); ++j)
      worst = std::max(worst, std::abs((*map)[i * ref.cols() + j] - ref(i, j)) / ref(i, j));
  EXPECT_LT(worst, 1e-5);
}

TEST(FrameMetric, ClipDistanceMatchesTheMetricsAndItsPhase) {
  auto set = plm::builtin_stimulus_set("default21");
  ASSERT_TRUE(set.ok());
  const plm::Metric m = plm::testing::metric_of({term(Component::angles, Shaping::manhattan), term(Component::positions, Shaping::squared)});
  const plm::FrameMetric fm = compile(m);
  for (auto [x, y] : {std::pair{0, 1}, {0, 15}, {3, 20}, {7, 7}}) {
    const plm::WalkerFeatures a = m.prepare(set->walkers[x]), b = m.prepare(set->walkers[y]);
    int phase = -1;
    const double ref = m.clip_distance(a, b, &phase);
    auto got = fm.clip_distance(plm::pack_features(a), plm::pack_features(b));
    ASSERT_TRUE(got.ok());
    EXPECT_NEAR(got->distance, ref, 1e-5 * ref + 1e-9) << x << " " << y;
    // Equal phases, unless two phases tie within the float error.
    if (got->phase != phase) {
      EXPECT_NEAR(m.aligned_distance(a, b, got->phase), ref, 1e-5 * ref) << x << " " << y;
    }
  }
}

TEST(FrameMetric, PowerAndSigmoidOfZeroDifferencesAreZero) {
  plm::FrameFeatures f(2, 3);  // two identical frames; padding lanes are zero differences too
  for (Component c : kComponents)
    for (Shaping s : {Shaping::power, Shaping::sigmoid}) {
      auto fm = plm::FrameMetric::create(3, {{c, s, 0.5, 2.0, {1.0, 1.0, 1.0}}});
      ASSERT_TRUE(fm.ok());
      EXPECT_EQ(fm->distance(f, 0, f, 1), 0.0f);
    }
}

TEST(FrameMetric, BadTermsAreErrors) {
  auto make = [](std::vector<double> w, Shaping s = Shaping::squared, double n = 1.0, double scale = 1.0) {
    return plm::FrameMetric::create(3, {{Component::positions, s, n, scale, std::move(w)}});
  };
  EXPECT_TRUE(make({1, 0, 2}).ok());
  EXPECT_FALSE(make({1, 2}).ok());
  EXPECT_NE(make({1, 2}).error().to_string().find("2 joint weights for 3 joints"), std::string::npos);
  EXPECT_FALSE(make({1, -1, 0}).ok());
  EXPECT_FALSE(make({1, NAN, 0}).ok());
  EXPECT_FALSE(make({1, 1, 1}, Shaping::squared, 1.0, 0.0).ok());
  EXPECT_FALSE(make({1, 1, 1}, Shaping::power, 0.0).ok());
  EXPECT_FALSE(plm::FrameMetric::create(-1, {}).ok());
}

TEST(FrameMetric, MismatchedFramesAreNaNOrErrors) {
  auto fm = plm::FrameMetric::create(3, {{Component::positions, Shaping::squared, 1, 1, {1, 1, 1}}});
  ASSERT_TRUE(fm.ok());
  const plm::FrameFeatures three(4, 3), four(4, 4);
  EXPECT_TRUE(std::isnan(fm->distance(three, 0, four, 0)));
  EXPECT_TRUE(std::isnan(fm->distance(three, 0, three, 4)));
  EXPECT_TRUE(std::isnan(fm->distance(three, -1, three, 0)));
  float out[4];
  EXPECT_FALSE(fm->distances(three, 0, three, 2, 5, out));
  EXPECT_FALSE(fm->distances(three, 0, four, 0, 4, out));
  EXPECT_FALSE(fm->motion_map(three, four).ok());
  EXPECT_NE(fm->motion_map(four, three).error().to_string().find("metric is for 3 joints, frames have 4"), std::string::npos);
  std::vector<float> small(15);
  EXPECT_FALSE(fm->motion_map(three, three, std::span<float>(small)).ok());
  EXPECT_FALSE(fm->clip_distance(three, plm::FrameFeatures(5, 3)).ok());
  EXPECT_FALSE(fm->clip_distance(plm::FrameFeatures(0, 3), plm::FrameFeatures(0, 3)).ok());
}

}  // namespace
