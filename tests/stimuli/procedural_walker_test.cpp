// The procedural gait generator and default21: distinct, deterministic,
// grounded walkers with human joint ranges and the group tendencies.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>

#include "stimuli/forward_kinematics.h"
#include "stimuli/mannequin.h"
#include "stimuli/procedural_walker.h"

namespace plm {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

const StimulusSet& default21() {
  static const StimulusSet set = [] {
    auto r = builtin_stimulus_set("default21");
    EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().to_string());
    return std::move(r).value();
  }();
  return set;
}

// Signed angle from a to b about `axis`, radians.
double signed_angle(const Vec3& a, const Vec3& b, const Vec3& axis) {
  return std::atan2(a.cross(b).dot(axis), a.dot(b));
}

// Joint angles measured geometrically from FK, as an observer would, not
// read back from the generator's parameters.
struct Angles {
  double knee, hip, elbow, ankle;  // radians; flexion positive
};

Angles measure(const Skeleton& s, const GlobalPose& g, bool left) {
  using namespace mannequin_joint;
  const int thigh = left ? thigh_l : thigh_r, calf = left ? calf_l : calf_r;
  const int foot = left ? foot_l : foot_r, toe = left ? toe_l : toe_r;
  const int upper = left ? upperarm_l : upperarm_r, fore = left ? forearm_l : forearm_r;
  const int hand = left ? hand_l : hand_r;
  Angles a;
  const Vec3 thigh_dir = g.positions[calf] - g.positions[thigh];
  const Vec3 shank_dir = g.positions[foot] - g.positions[calf];
  a.knee = signed_angle(thigh_dir, shank_dir, g.rotations[thigh] * Vec3::UnitX());
  const Vec3 d = g.rotations[pelvis].conjugate() * thigh_dir.normalized();
  a.hip = std::atan2(d.z(), -d.y());
  const Vec3 arm_dir = g.positions[fore] - g.positions[upper];
  const Vec3 forearm_dir = g.positions[hand] - g.positions[fore];
  a.elbow = -signed_angle(arm_dir, forearm_dir, g.rotations[upper] * Vec3::UnitX());
  // Ankle: shank-to-foot angle against the same angle in the rest pose.
  const Vec3 foot_dir = g.positions[toe] - g.positions[foot];
  const double rest = signed_angle(Vec3(0, -1, 0), s.offsets[toe], Vec3::UnitX());
  a.ankle = signed_angle(shank_dir, foot_dir, g.rotations[calf] * Vec3::UnitX()) - rest;
  return a;
}

TEST(ProceduralWalker, Default21Has14MaleAnd7FemaleDistinctWalkers) {
  const StimulusSet& set = default21();
  ASSERT_EQ(set.walkers.size(), 21u);
  int male = 0, female = 0;
  std::set<std::string> ids;
  for (const Walker& w : set.walkers) {
    ids.insert(w.id);
    if (w.label == "male") {
      ++male;
      EXPECT_EQ(w.id[0], 'M') << w.id;
    }
    if (w.label == "female") {
      ++female;
      EXPECT_EQ(w.id[0], 'F') << w.id;
    }
    EXPECT_EQ(w.style.size(), set.style_names.size());
    EXPECT_TRUE(nlohmann::json::parse(w.source).contains("generator")) << w.id;
  }
  EXPECT_EQ(male, 14);
  EXPECT_EQ(female, 7);
  EXPECT_EQ(ids.size(), 21u);
  for (int i = 1; i <= 14; ++i) EXPECT_TRUE(set.find("M" + std::to_string(i)));
  for (int i = 1; i <= 7; ++i) EXPECT_TRUE(set.find("F" + std::to_string(i)));
  // Distinct motions: every pair differs by a clear pose difference somewhere.
  for (size_t a = 0; a < set.walkers.size(); ++a)
    for (size_t b = a + 1; b < set.walkers.size(); ++b) {
      const auto& wa = set.walkers[a];
      const auto& wb = set.walkers[b];
      double diff = std::abs(wa.loop.frame_count() - wb.loop.frame_count());
      for (int f = 0; f < std::min(wa.loop.frame_count(), wb.loop.frame_count()); ++f)
        for (int j = 0; j < mannequin_joint::count; ++j)
          diff = std::max(diff, angle_between(wa.loop.frames[f].local_rotations[j],
                                              wb.loop.frames[f].local_rotations[j]));
      EXPECT_GT(diff, 2 * kDeg) << wa.id << " vs " << wb.id;
    }
}

TEST(ProceduralWalker, DeterministicHash) {
  auto a = builtin_stimulus_set("default21");
  auto b = builtin_stimulus_set("default21");
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->hash, b->hash);
  EXPECT_EQ(a->hash, compute_stimulus_set_hash(*a));
  EXPECT_EQ(a->hash.size(), 64u);
  // A different seed gives different walkers (the seed really drives them).
  const auto s1 = default21_styles(kDefault21Seed);
  const auto s2 = default21_styles(kDefault21Seed + 1);
  EXPECT_NE(s1[0].style.to_vector(), s2[0].style.to_vector());
  EXPECT_EQ(s1[0].style.to_vector(), default21_styles(kDefault21Seed)[0].style.to_vector());
}

// Sessions record the set's hash; a resumed or merged default21 session is
// refused when the hash differs. So the built-in set must stay the set the
// sessions recorded, generated sequentially or on any number of cores. (The
// loops are generated in parallel; a change here means the generator changed.)
TEST(ProceduralWalker, BuiltinSetIsTheOneSessionsRecorded) {
  auto set = builtin_stimulus_set("default21");
  ASSERT_TRUE(set.ok());
  EXPECT_EQ(set->hash, "62e8202271d1befc2d41a05fbf1b16412beb99bea45da2c25fbe749c72726445");
  // The same loops one at a time, in order.
  const auto draws = default21_styles(kDefault21Seed);
  for (size_t i = 0; i < draws.size(); ++i) {
    const Clip one = generate_gait_loop(draws[i].style, 120.0);
    ASSERT_EQ(one.frame_count(), set->walkers[i].loop.frame_count()) << i;
    for (int f = 0; f < one.frame_count(); ++f)
      ASSERT_EQ(one.frames[f].root_translation, set->walkers[i].loop.frames[f].root_translation) << i << " " << f;
  }
}

TEST(ProceduralWalker, SavesAndLoadsWithTheSameHash) {
  const StimulusSet& set = default21();
  const auto path = (std::filesystem::temp_directory_path() / "plm_default21_roundtrip.json").string();
  ASSERT_TRUE(save_stimulus_set(set, path).ok());
  auto loaded = load_stimulus_set(path);
  ASSERT_TRUE(loaded.ok()) << loaded.error().to_string();
  EXPECT_EQ(loaded->hash, set.hash);
  EXPECT_EQ(loaded->style_names, set.style_names);
  EXPECT_EQ(loaded->walkers.size(), 21u);
  EXPECT_EQ(loaded->walkers[3].style, set.walkers[3].style);
  std::filesystem::remove(path);
}

TEST(ProceduralWalker, BuiltinNames) {
  EXPECT_TRUE(is_builtin_set_name("default21"));
  EXPECT_FALSE(is_builtin_set_name("default22"));
  auto r = builtin_stimulus_set("nonsense");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().to_string().find("nonsense"), std::string::npos);
  EXPECT_NE(r.error().message.find("default21"), std::string::npos);
  auto opened = open_stimulus_set("default21");
  ASSERT_TRUE(opened.ok());
  EXPECT_EQ(opened->hash, default21().hash);
}

TEST(ProceduralWalker, PeriodAndSeamlessLoop) {
  for (const Walker& w : default21().walkers) {
    EXPECT_EQ(w.loop.frame_rate, 120.0);
    EXPECT_GE(w.period, 0.9) << w.id;
    EXPECT_LE(w.period, 1.3) << w.id;
    EXPECT_NEAR(w.period, w.loop.frame_count() / 120.0, 1e-12) << w.id;
    // The wrap (last frame -> frame 0) is no bigger a step than the typical
    // frame-to-frame step: measured on global joint positions.
    const auto pos = global_positions(w.loop);
    std::vector<double> steps;
    const int n = w.loop.frame_count();
    for (int f = 0; f < n; ++f) {
      double d = 0;
      for (int j = 0; j < mannequin_joint::count; ++j) d += (pos[(f + 1) % n][j] - pos[f][j]).norm();
      steps.push_back(d);
    }
    const double wrap = steps.back();
    std::nth_element(steps.begin(), steps.begin() + n / 2, steps.end());
    EXPECT_LE(wrap, 2.0 * steps[n / 2]) << w.id;
    EXPECT_GE(w.seam_error, 0.0);
    EXPECT_LE(w.seam_error, 2.0) << w.id;
  }
}

TEST(ProceduralWalker, FeetStayOnTheFloor) {
  for (const Walker& w : default21().walkers) {
    double lowest_ever = 1e9, highest_contact = -1e9;
    for (const Pose& p : w.loop.frames) {
      const double low = lowest_foot_point(w.loop.skeleton, p);
      lowest_ever = std::min(lowest_ever, low);
      // The stance foot touches the floor in every frame.
      highest_contact = std::max(highest_contact, low);
    }
    EXPECT_GE(lowest_ever, -0.01) << w.id << " sinks into the floor";
    EXPECT_LE(highest_contact, 0.03) << w.id << " floats above the floor";
  }
}

TEST(ProceduralWalker, SwingFootClearsTheFloorAndFeetAlternate) {
  using namespace mannequin_joint;
  for (const Walker& w : default21().walkers) {
    // Per frame: which foot is lower. Each foot must be the stance foot for a
    // good part of the cycle and lifted well clear in mid-swing.
    int left_stance = 0;
    double max_left_lift = 0, max_right_lift = 0;
    for (const Pose& p : w.loop.frames) {
      const GlobalPose g = forward_kinematics(w.loop.skeleton, p);
      auto lowest = [&](int foot, int toe) {
        const Vec3 end = g.positions[toe] + g.rotations[toe] * w.loop.skeleton.end_offsets[toe];
        return std::min({g.positions[foot].y(), g.positions[toe].y(), end.y()});
      };
      const double l = lowest(foot_l, toe_l), r = lowest(foot_r, toe_r);
      if (l < r) ++left_stance;
      max_left_lift = std::max(max_left_lift, l - r);
      max_right_lift = std::max(max_right_lift, r - l);
    }
    const double frac = double(left_stance) / w.loop.frame_count();
    EXPECT_GT(frac, 0.35) << w.id;
    EXPECT_LT(frac, 0.65) << w.id;
    EXPECT_GT(max_left_lift, 0.04) << w.id;
    EXPECT_GT(max_right_lift, 0.04) << w.id;
  }
}

TEST(ProceduralWalker, JointAnglesInHumanRanges) {
  for (const Walker& w : default21().walkers) {
    double knee_min = 1e9, knee_max = -1e9, hip_min = 1e9, hip_max = -1e9;
    double elbow_min = 1e9, elbow_max = -1e9, ankle_abs = 0;
    for (const Pose& p : w.loop.frames) {
      const GlobalPose g = forward_kinematics(w.loop.skeleton, p);
      for (bool left : {true, false}) {
        const Angles a = measure(w.loop.skeleton, g, left);
        knee_min = std::min(knee_min, a.knee), knee_max = std::max(knee_max, a.knee);
        hip_min = std::min(hip_min, a.hip), hip_max = std::max(hip_max, a.hip);
        elbow_min = std::min(elbow_min, a.elbow), elbow_max = std::max(elbow_max, a.elbow);
        ankle_abs = std::max(ankle_abs, std::abs(a.ankle));
      }
    }
    EXPECT_GE(knee_min, 0.0) << w.id << " knee hyperextended";
    EXPECT_LE(knee_max, 75 * kDeg) << w.id;
    EXPECT_GE(knee_max, 45 * kDeg) << w.id << " no swing-phase knee flexion";
    EXPECT_GE(hip_min, -25 * kDeg) << w.id;
    EXPECT_LE(hip_max, 40 * kDeg) << w.id;
    EXPECT_GE(hip_max - hip_min, 25 * kDeg) << w.id << " hip barely moves";
    EXPECT_GE(elbow_min, 0.0) << w.id << " elbow bent backwards";
    EXPECT_LE(elbow_max, 90 * kDeg) << w.id;
    EXPECT_LE(ankle_abs, 30 * kDeg) << w.id;
  }
}

// Mean of one style entry over a group.
double group_mean(const StimulusSet& set, const std::string& label, const std::string& name) {
  const size_t k = std::find(set.style_names.begin(), set.style_names.end(), name) - set.style_names.begin();
  double sum = 0;
  int n = 0;
  for (const Walker& w : set.walkers)
    if (w.label == label) sum += w.style.at(k), ++n;
  return sum / n;
}

TEST(ProceduralWalker, GroupTendencies) {
  const StimulusSet& set = default21();
  EXPECT_GT(group_mean(set, "female", "hip_sway"), group_mean(set, "male", "hip_sway"));
  EXPECT_GT(group_mean(set, "female", "pelvis_rotation"), group_mean(set, "male", "pelvis_rotation"));
  EXPECT_GT(group_mean(set, "male", "shoulder_sway"), group_mean(set, "female", "shoulder_sway"));
  EXPECT_GT(group_mean(set, "male", "arm_swing"), group_mean(set, "female", "arm_swing"));
  EXPECT_GT(group_mean(set, "male", "stride"), group_mean(set, "female", "stride"));
  EXPECT_GT(group_mean(set, "female", "cadence"), group_mean(set, "male", "cadence"));
  // The style is visible in the motion, not only in the numbers: measured
  // lateral pelvis excursion is larger on average for the female walkers.
  auto excursion = [](const Walker& w) {
    double lo = 1e9, hi = -1e9;
    for (const Pose& p : w.loop.frames) lo = std::min(lo, p.root_translation.x()), hi = std::max(hi, p.root_translation.x());
    return hi - lo;
  };
  double m = 0, f = 0;
  for (const Walker& w : set.walkers) (w.label == "male" ? m : f) += excursion(w);
  EXPECT_GT(f / 7, m / 14);
}

// The simulated observer's style truth (experiment/observer.cpp): Euclidean
// distance of style vectors whose entries are centred and scaled to unit SD
// (population SD) over the set; a constant entry is skipped.
std::vector<std::vector<double>> style_truth(const std::vector<std::vector<double>>& styles) {
  const size_t n = styles.size(), d = styles[0].size();
  std::vector<double> mean(d, 0.0), var(d, 0.0);
  for (const auto& s : styles)
    for (size_t k = 0; k < d; ++k) mean[k] += s[k] / double(n);
  for (const auto& s : styles)
    for (size_t k = 0; k < d; ++k) var[k] += (s[k] - mean[k]) * (s[k] - mean[k]) / double(n);
  std::vector<std::vector<double>> t(n, std::vector<double>(n, 0.0));
  for (size_t a = 0; a < n; ++a)
    for (size_t b = 0; b < n; ++b) {
      double sum = 0;
      for (size_t k = 0; k < d; ++k) {
        if (var[k] <= 1e-12) continue;
        const double x = (styles[a][k] - styles[b][k]) / std::sqrt(var[k]);
        sum += x * x;
      }
      t[a][b] = std::sqrt(sum);
    }
  return t;
}

// A walker's mean truth distance to the other members of each group.
struct GroupDistance {
  double male = 0, female = 0;
  double own_over_other(const std::string& label) const {
    return label == "male" ? male / female : female / male;
  }
};

GroupDistance group_distance(const std::vector<std::vector<double>>& t, const std::vector<std::string>& labels,
                             size_t i) {
  GroupDistance g;
  int males = 0, females = 0;
  for (size_t j = 0; j < t.size(); ++j) {
    if (j == i) continue;
    if (labels[j] == "male") g.male += t[i][j], ++males;
    else g.female += t[i][j], ++females;
  }
  g.male /= males, g.female /= females;
  return g;
}

// Walkers' ids, labels and style truth distances.
struct StyleTruth {
  std::vector<std::string> ids, labels;
  std::vector<std::vector<double>> t;
};

StyleTruth truth_of(const StimulusSet& set) {
  StyleTruth d;
  std::vector<std::vector<double>> styles;
  for (const Walker& w : set.walkers) d.ids.push_back(w.id), d.labels.push_back(w.label), styles.push_back(w.style);
  d.t = style_truth(styles);
  return d;
}

// The same for the walkers default21's generator draws from another seed.
StyleTruth drawn_truth(uint64_t seed) {
  StyleTruth d;
  std::vector<std::vector<double>> styles;
  for (const WalkerDraw& w : default21_styles(seed)) {
    d.ids.push_back(w.id), d.labels.push_back(w.label);
    styles.push_back(w.style.to_vector());
  }
  d.t = style_truth(styles);
  return d;
}

// Standardised style vectors separate the groups (what the simulated observer
// relies on): mean between-group distance clearly exceeds the within-group one.
TEST(ProceduralWalker, StyleDistanceSeparatesGroups) {
  const StyleTruth d = truth_of(default21());
  double within = 0, between = 0;
  int nw = 0, nb = 0;
  for (size_t a = 0; a < d.t.size(); ++a)
    for (size_t b = a + 1; b < d.t.size(); ++b) {
      if (d.labels[a] == d.labels[b]) within += d.t[a][b], ++nw;
      else between += d.t[a][b], ++nb;
    }
  EXPECT_GT(between / nb, 1.2 * within / nw);
}

// As the docs and the paper have it: in the observer's truth F1 is nearer the
// male walkers and M14 nearer the female ones, by a clear margin; every other
// walker (ambiguity 0, the negative control) is nearer its own group.
TEST(ProceduralWalker, F1AndM14SitWithTheOtherGroupInTheStyleTruth) {
  const StimulusSet& set = default21();
  const StyleTruth d = truth_of(set);
  for (size_t i = 0; i < d.ids.size(); ++i) {
    const GroupDistance g = group_distance(d.t, d.labels, i);
    const double ratio = g.own_over_other(d.labels[i]);
    const std::string msg = d.ids[i] + ": to males " + std::to_string(g.male) + ", to females " + std::to_string(g.female);
    if (d.ids[i] == "F1" || d.ids[i] == "M14") {
      EXPECT_GT(ratio, 1.2) << msg;  // own group clearly further
      EXPECT_EQ(nlohmann::json::parse(set.walkers[i].source)["generator"]["ambiguity"], 0.9) << msg;
    } else {
      EXPECT_LT(ratio, 0.9) << msg;  // own group clearly nearer
      EXPECT_EQ(nlohmann::json::parse(set.walkers[i].source)["generator"]["ambiguity"], 0.0) << msg;
    }
  }
}

// Not a lucky seed: the generator puts F1 and M14 with the other group, by a
// clear margin, for every one of 200 other seeds.
TEST(ProceduralWalker, AmbiguousWalkersAreMisplacedWhateverTheSeed) {
  for (uint64_t seed = kDefault21Seed + 1; seed <= kDefault21Seed + 200; ++seed) {
    const StyleTruth d = drawn_truth(seed);
    for (size_t i = 0; i < d.ids.size(); ++i) {
      if (d.ids[i] != "F1" && d.ids[i] != "M14") continue;
      EXPECT_GT(group_distance(d.t, d.labels, i).own_over_other(d.labels[i]), 1.1) << d.ids[i] << " seed " << seed;
    }
  }
}

}  // namespace
}  // namespace plm
