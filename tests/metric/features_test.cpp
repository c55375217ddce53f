// Angle distance, velocities and phase search on hand-made clips with known answers.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "metric/clip_alignment.h"
#include "metric/components.h"
#include "metric/features.h"
#include "metric/metric.h"
#include "metric/shaping.h"
#include "stimuli/forward_kinematics.h"
#include "synthetic_walkers.h"

namespace {


// Mannequin at rest except the left upper arm swinging about X by amp·sin(2πf/F + ph).
plm::Walker swinging_arm(double amp, double ph, int frames = 80, double rate = 80.0) {
  plm::Walker w;
  w.id = "arm";
  w.loop.skeleton = plm::mannequin_skeleton();
  w.loop.frame_rate = rate;
  const int J = w.loop.skeleton.joint_count();
  for (int f = 0; f < frames; ++f) {
    plm::Pose p;
    p.local_rotations.assign(J, plm::Quat::Identity());
    p.local_rotations[plm::mannequin_joint::upperarm_l] =
        plm::axis_angle(plm::Vec3::UnitX(), amp * std::sin(2 * std::numbers::pi * f / frames + ph));
    w.loop.frames.push_back(p);
  }
  return w;
}

TEST(AngleDistance, KnownRotations) {
  plm::WalkerFeatures a, b;
  a.samples = b.samples = 1;
  a.rotations = {{plm::axis_angle(plm::Vec3::UnitY(), 0.3), plm::Quat::Identity()}};
  // −q is the same rotation: distance 0 for the second joint despite the sign flip.
  b.rotations = {{plm::axis_angle(plm::Vec3::UnitY(), -0.4), plm::Quat(-1, 0, 0, 0)}};
  double x[2];
  plm::joint_differences(plm::Component::angles, a, 0, b, 0, x);
  EXPECT_NEAR(x[0], 0.7, 1e-12);
  EXPECT_NEAR(x[1], 0.0, 1e-12);
}

TEST(Shaping, Definitions) {
  EXPECT_DOUBLE_EQ(plm::shape(plm::Shaping::squared, 0.5), 0.25);
  EXPECT_DOUBLE_EQ(plm::shape(plm::Shaping::manhattan, -0.5), 0.5);
  EXPECT_DOUBLE_EQ(plm::shape(plm::Shaping::sigmoid, 1.0), 0.5);
  EXPECT_DOUBLE_EQ(plm::shape(plm::Shaping::sigmoid, 1.0, 1.0, 0.5), 2.0 / 3.0);  // x/s = 2
  EXPECT_NEAR(plm::shape(plm::Shaping::power, 0.25, 0.5), 0.5, 1e-15);
  EXPECT_DOUBLE_EQ(plm::shape(plm::Shaping::power, 0.0, 0.3), 0.0);
}

TEST(Velocities, CentralDifferencesAtNativeRateOfARotatingArm) {
  // The elbow (forearm origin) moves on a circle of radius = upper-arm length about the shoulder;
  // with angle θ(t) = A sin(ωt), its speed is |θ'(t)|·r (up to the O(h²) central-difference error).
  const int F = 400;
  const double rate = 200.0, A = 0.5;
  const plm::Walker w = swinging_arm(A, 0.0, F, rate);
  const auto v = plm::loop_velocities(w.loop);
  // Distance of the elbow from the shoulder's X axis.
  const plm::Vec3 off = w.loop.skeleton.offsets[plm::mannequin_joint::forearm_l];
  const double r = std::hypot(off.y(), off.z());
  const double omega = 2 * std::numbers::pi * rate / F;
  for (int f : {0, 50, 100, 173}) {
    const double t = f / rate;
    const double expected = std::abs(A * omega * std::cos(omega * t)) * r;
    EXPECT_NEAR(v[f][plm::mannequin_joint::forearm_l].norm(), expected, 2e-3 * A * omega * r) << "frame " << f;
  }
  // Joints not below the arm do not move.
  EXPECT_NEAR(v[10][plm::mannequin_joint::head].norm(), 0.0, 1e-12);
  // Wrap-around: frame 0 uses the last frame as its predecessor, so it is not a one-sided difference.
  EXPECT_NEAR(v[0][plm::mannequin_joint::forearm_l].norm(), A * omega * r, 2e-3 * A * omega * r);
}

TEST(Velocities, ResamplingKeepsTheClipsOwnFrameRate) {
  // Same motion at two frame rates (the same period): velocities in m/s agree after resampling.
  const plm::Walker fast = swinging_arm(0.4, 0.2, 240, 240.0);
  const plm::Walker slow = swinging_arm(0.4, 0.2, 60, 60.0);
  const auto fa = plm::compute_features(fast, 30), sl = plm::compute_features(slow, 30);
  for (int s = 0; s < 30; s += 7)
    EXPECT_NEAR(fa.velocities[s][plm::mannequin_joint::hand_l].norm(),
                sl.velocities[s][plm::mannequin_joint::hand_l].norm(), 0.02);
}

TEST(PhaseSearch, ClipAgainstItselfShiftedByKSamples) {
  const int N = 50;
  const plm::Walker base = plm::testing::synthetic_walker(3, 11, 100, 50.0);
  for (int k : {0, 7, 23, 49}) {
    // Shift the loop by k samples (100 frames / 50 samples = 2 frames per sample).
    plm::Walker shifted = base;
    for (int f = 0; f < 100; ++f) shifted.loop.frames[f] = base.loop.frames[(f + 2 * k) % 100];
    plm::Metric m;
    m.samples_per_cycle = N;
    plm::MetricTerm t{plm::Component::angles, plm::Shaping::manhattan, 1.0, 1.0, std::vector<double>(9, 1.0)};
    m.terms = {t};
    int phase = -1;
    // shifted_i = base_{i+k}, so against base its best match is at phase k (and −k the other way).
    const double d = m.clip_distance(m.prepare(shifted), m.prepare(base), &phase);
    EXPECT_EQ(phase, k) << "k = " << k;
    EXPECT_NEAR(d, 0.0, 1e-6);  // acos near 1 limits the precision to ~1e-8 rad
    const double d2 = m.clip_distance(m.prepare(base), m.prepare(shifted), &phase);
    EXPECT_EQ(phase, (N - k) % N);
    EXPECT_NEAR(d2, 0.0, 1e-6);
  }
}

TEST(PhaseSearch, CyclicDiagonalMeans) {
  Eigen::MatrixXd D = Eigen::MatrixXd::Constant(4, 4, 5.0);
  for (int i = 0; i < 4; ++i) D(i, (i + 3) % 4) = 1.0;
  const auto best = plm::best_cyclic_phase(D);
  EXPECT_EQ(best.phase, 3);
  EXPECT_DOUBLE_EQ(best.mean, 1.0);
}

TEST(FrameDistance, PositionsOfTheSwingingArm) {
  // Frame 0 of an arm at +0.3 rad against the rest pose: only the forearm and hand
  // move; the elbow is displaced by the chord 2r·sin(θ/2).
  const plm::Walker a = swinging_arm(0.3, std::numbers::pi / 2, 8, 8.0), rest = swinging_arm(0.0, 0.0, 8, 8.0);
  plm::Metric m;
  std::vector<double> w(9, 0.0);
  w[4] = 1.0;  // forearm group: forearm_l and forearm_r
  m.terms = {{plm::Component::positions, plm::Shaping::manhattan, 1.0, 1.0, w}};
  m.calibration_c = 0.25;  // a calibration to D, never part of the distance
  const plm::Vec3 off = a.loop.skeleton.offsets[plm::mannequin_joint::forearm_l];
  const double r = std::hypot(off.y(), off.z());
  EXPECT_NEAR(m.frame_distance(a, 0, rest, 0), 2 * r * std::sin(0.15), 1e-9);
  EXPECT_EQ(m.frame_distance(a, 0, a, 0), 0.0);
}

}  // namespace
