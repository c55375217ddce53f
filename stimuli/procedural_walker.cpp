#include "stimuli/procedural_walker.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <numbers>

#include "stimuli/forward_kinematics.h"
#include "stimuli/gait_loop.h"
#include "stimuli/mannequin.h"
#include "stimuli/parallel.h"

namespace plm {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// ---------------------------------------------------------------------------
// Normative sagittal gait curves (degrees against percent of the gait cycle,
// 0 = heel strike of the same leg), read off the usual textbook plots of
// healthy adult walking (Winter; Perry). Positive = flexion / dorsiflexion.
struct Key {
  double percent, degrees;
};

const std::vector<Key> kHipFlexion = {
    {0, 30}, {10, 27}, {20, 18}, {30, 9}, {40, 1}, {50, -7}, {55, -9}, {60, -5}, {65, 3},
    {70, 13}, {75, 21}, {80, 28}, {87, 32}, {93, 31}, {100, 30}};
// The knee's double hump: loading-response flexion in stance, large flexion in swing.
const std::vector<Key> kKneeFlexion = {
    {0, 4}, {5, 10}, {12, 17}, {18, 18}, {25, 13}, {35, 6}, {42, 4}, {50, 9}, {55, 18},
    {60, 35}, {65, 50}, {70, 59}, {73, 61}, {78, 57}, {85, 40}, {92, 18}, {97, 7}, {100, 4}};
const std::vector<Key> kAnkleDorsiflexion = {
    {0, 0}, {6, -5}, {12, -2}, {20, 4}, {30, 8}, {40, 11}, {47, 12}, {52, 8}, {57, 0},
    {62, -12}, {66, -16}, {70, -12}, {75, -5}, {82, 0}, {90, 1}, {100, 0}};
// Toes extend (bend up) in push-off while the heel rises.
const std::vector<Key> kToeExtension = {
    {0, 4}, {10, 0}, {40, 0}, {50, 8}, {57, 20}, {63, 24}, {69, 10}, {77, 0}, {90, 2}, {100, 4}};

constexpr int kHarmonics = 6;

// cos and sin of w_k = 2πkφ, k = 1..kHarmonics, at one phase: what every
// curve of a leg needs there, computed once (they were computed per curve:
// three quarters of a built-in set's trigonometry). The same w_k, so the same
// values.
struct Harmonics {
  double cos_w[kHarmonics], sin_w[kHarmonics];
  explicit Harmonics(double phase) {
    for (int k = 0; k < kHarmonics; ++k) {
      const double w = 2.0 * std::numbers::pi * double(k + 1) * phase;
      cos_w[k] = std::cos(w);
      sin_w[k] = std::sin(w);
    }
  }
};

// A periodic curve as a truncated Fourier series: value(φ) = a0 + Σ a_k cos 2πkφ + b_k sin 2πkφ.
struct Fourier {
  double a0 = 0;
  double a[kHarmonics] = {}, b[kHarmonics] = {};  // harmonics 1..kHarmonics
  double operator()(const Harmonics& h) const {
    double v = a0;
    for (int k = 0; k < kHarmonics; ++k) v += a[k] * h.cos_w[k] + b[k] * h.sin_w[k];
    return v;
  }
};

// Periodic linear interpolation of key points at a phase in [0, 1), radians.
double interpolate_keys(const std::vector<Key>& keys, double phase) {
  const double p = 100.0 * phase;
  for (size_t i = 0; i + 1 < keys.size(); ++i)
    if (p <= keys[i + 1].percent) {
      const double u = (p - keys[i].percent) / (keys[i + 1].percent - keys[i].percent);
      return kDeg * (keys[i].degrees + u * (keys[i + 1].degrees - keys[i].degrees));
    }
  return kDeg * keys.back().degrees;
}

// Few harmonics keep the trajectories smooth (the key points are a polyline)
// while keeping the double hump of the knee and the push-off of the ankle.
// The harmonics at the fit's sample phases, shared by the four curves.
constexpr int kFitSamples = 360;
const std::vector<Harmonics>& fit_harmonics() {
  static const std::vector<Harmonics> h = [] {
    std::vector<Harmonics> out;
    for (int s = 0; s < kFitSamples; ++s) out.emplace_back(double(s) / kFitSamples);
    return out;
  }();
  return h;
}

Fourier fit_fourier(const std::vector<Key>& keys) {
  Fourier f;
  const std::vector<Harmonics>& h = fit_harmonics();
  for (int s = 0; s < kFitSamples; ++s) {
    const double phase = double(s) / kFitSamples;
    const double v = interpolate_keys(keys, phase);
    f.a0 += v / kFitSamples;
    for (int k = 0; k < kHarmonics; ++k) {
      f.a[k] += 2.0 * v * h[s].cos_w[k] / kFitSamples;
      f.b[k] += 2.0 * v * h[s].sin_w[k] / kFitSamples;
    }
  }
  return f;
}

struct GaitCurves {
  Fourier hip, knee, ankle, toe;
};

const GaitCurves& gait_curves() {
  static const GaitCurves c{fit_fourier(kHipFlexion), fit_fourier(kKneeFlexion),
                            fit_fourier(kAnkleDorsiflexion), fit_fourier(kToeExtension)};
  return c;
}

double wrap01(double phase) { return phase - std::floor(phase); }
double cycle(double phase, double at) { return std::cos(2.0 * std::numbers::pi * (phase - at)); }

// Raised-cosine bump of total width `width` centred at `centre` (phase units,
// wrapping): smooth and exactly periodic.
double bump(double phase, double centre, double width) {
  double d = wrap01(phase - centre + 0.5) - 0.5;
  if (std::abs(d) >= 0.5 * width) return 0.0;
  return 0.5 * (1.0 + std::cos(2.0 * std::numbers::pi * d / width));
}

Quat rx(double a) { return axis_angle(Vec3::UnitX(), a); }
Quat ry(double a) { return axis_angle(Vec3::UnitY(), a); }
Quat rz(double a) { return axis_angle(Vec3::UnitZ(), a); }

// Sagittal leg angles of one leg at its own phase (0 = its heel strike), radians.
struct LegAngles {
  double hip, knee, ankle, toe;
};

LegAngles leg_angles(const GaitStyle& s, double phase) {
  const GaitCurves& c = gait_curves();
  const Harmonics h(phase);
  LegAngles l;
  // Stride scales the hip excursion about its mean (longer steps, same posture).
  l.hip = c.hip.a0 + s.stride * (c.hip(h) - c.hip.a0);
  // Knee flexion scales above its heel-strike value; never hyperextended.
  const double knee0 = 4.0 * kDeg;
  l.knee = std::max(0.5 * kDeg, knee0 + s.knee_flexion * (c.knee(h) - knee0));
  // Vertical bob: extra plantarflexion in mid/late stance lifts the heel, so
  // the contact solve raises the body on that leg.
  const double heel_rise = s.vertical_bob * bump(phase, 0.36, 0.4);
  l.ankle = c.ankle(h) - heel_rise;
  l.toe = std::max(0.0, c.toe(h)) + heel_rise;
  return l;
}

// Pose at gait phase φ ∈ [0,1) (0 = left heel strike), pelvis at height 0.
Pose pose_at(const GaitStyle& s, double phase) {
  using namespace mannequin_joint;
  Pose p;
  p.local_rotations.assign(count, Quat::Identity());

  // Pelvis: yaw brings the leading leg's hip forward (left forward at left
  // heel strike, and +X is left so that is a negative yaw); obliquity drops
  // the swing side just after heel strike; small anterior tilt twice a cycle.
  // The two phases several joints follow, computed once (the same values).
  const double at_strike = cycle(phase, 0.0), at_mid_stance = cycle(phase, 0.28);
  const double yaw = -s.pelvis_rotation * at_strike;
  const double obliquity = s.pelvis_obliquity * cycle(phase, 0.15);
  const double tilt = 0.02 * cycle(2.0 * phase, 0.1);
  const Quat pelvis_q = ry(yaw) * rz(obliquity) * rx(tilt);
  p.local_rotations[pelvis] = pelvis_q;
  // Lateral sway toward the stance leg (peak at mid-stance), small fore-aft
  // surge twice a cycle (the body slows in early stance).
  const double sway = s.hip_sway * at_mid_stance;
  p.root_translation = Vec3(sway, 0.0, 0.008 * cycle(2.0 * phase, 0.15));

  // Thorax: forward lean, counter-rotation against the pelvis and lateral roll
  // over the stance leg (shoulder sway); split between spine and chest.
  const double thorax_yaw = 0.6 * s.shoulder_sway * at_strike;
  const double thorax_roll = -s.shoulder_sway * at_mid_stance;
  const Quat thorax = ry(thorax_yaw) * rz(thorax_roll) * rx(s.trunk_lean);
  const Quat trunk_local = pelvis_q.conjugate() * thorax;
  const Quat spine_q = Quat::Identity().slerp(0.5, trunk_local).normalized();
  p.local_rotations[spine] = spine_q;
  p.local_rotations[chest] = (spine_q.conjugate() * trunk_local).normalized();
  // The head stays nearly level and facing forward (gaze stabilisation).
  const Quat head_world = rx(0.3 * s.trunk_lean);
  const Quat neck_head = thorax.conjugate() * head_world;
  const Quat neck_q = Quat::Identity().slerp(0.5, neck_head).normalized();
  p.local_rotations[neck] = neck_q;
  p.local_rotations[head] = (neck_q.conjugate() * neck_head).normalized();

  // Arms swing against the same-side leg: the left arm is forward at the
  // right heel strike (φ = 0.5). The elbow flexes more as the arm comes forward.
  for (int side = 0; side < 2; ++side) {
    const bool left = side == 0;
    const double sign = left ? 1.0 : -1.0;  // mirror rotations about Y and Z
    const double forward = left ? cycle(phase, 0.5) : at_strike;
    const double flexion = -0.05 + s.arm_swing * forward;
    const double elbow = std::max(0.05, s.elbow_flexion + 0.35 * s.arm_swing * forward);
    // Clavicle: shoulder comes forward with the arm and lifts with the roll.
    const double protraction = 0.12 * s.arm_swing * forward;
    const double elevation = 0.3 * s.shoulder_sway * (left ? cycle(phase, 0.78) : at_mid_stance);
    p.local_rotations[left ? clavicle_l : clavicle_r] = ry(-sign * protraction) * rz(sign * elevation);
    p.local_rotations[left ? upperarm_l : upperarm_r] = rz(sign * s.arm_abduction) * rx(-flexion);
    p.local_rotations[left ? forearm_l : forearm_r] = rx(-elbow);
    p.local_rotations[left ? hand_l : hand_r] = rx(-0.1 - 0.05 * forward) * rz(sign * 0.05);
  }

  // Legs: the right leg runs half a cycle behind the left. Thighs are set in
  // the world frame then expressed against the pelvis, so the feet keep
  // pointing forward and stay under the hips despite pelvis yaw, obliquity
  // and sway (the stance leg adducts as the pelvis moves over it).
  const double adduction = -std::asin(std::clamp(sway / mannequin_leg_length(), -0.5, 0.5));
  for (int side = 0; side < 2; ++side) {
    const bool left = side == 0;
    const LegAngles l = leg_angles(s, wrap01(phase + (left ? 0.0 : 0.5)));
    const Quat thigh_world = ry(0.3 * yaw) * rz(adduction) * rx(-l.hip);
    p.local_rotations[left ? thigh_l : thigh_r] = (pelvis_q.conjugate() * thigh_world).normalized();
    p.local_rotations[left ? calf_l : calf_r] = rx(l.knee);
    p.local_rotations[left ? foot_l : foot_r] = rx(-l.ankle);
    p.local_rotations[left ? toe_l : toe_r] = rx(-l.toe);
  }
  return p;
}

// Small deterministic PRNG (splitmix64): identical streams on every platform,
// unlike std:: distributions.
struct SplitMix64 {
  uint64_t state;
  uint64_t next() {
    uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double uniform() { return double(next() >> 11) * 0x1.0p-53; }  // [0, 1)
  // Standard normal by Box–Muller, truncated to ±2.2 by redrawing.
  double normal() {
    for (;;) {
      const double u1 = 1.0 - uniform(), u2 = uniform();
      const double z = std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
      if (std::abs(z) <= 2.2) return z;
    }
  }
};

// Group tendencies (point-light walker studies: Kozlowski & Cutting 1977,
// Mather & Murdoch 1994, Troje 2002): female-style walkers take shorter,
// quicker steps, sway the hips and rotate the pelvis more; male-style walkers
// sway the shoulders more and swing the arms wider, held further from the body.
struct StylePrior {
  double male, female, spread;  // group means and the individual spread (SD)
};

const std::array<StylePrior, 12>& style_priors() {
  static const std::array<StylePrior, 12> p = {{
      {1.78, 1.93, 0.08},    // cadence, steps/s
      {1.05, 0.92, 0.07},    // stride scale
      {1.00, 1.00, 0.07},    // knee flexion scale
      {0.40, 0.30, 0.07},    // arm swing, rad
      {0.30, 0.38, 0.08},    // elbow flexion, rad
      {0.13, 0.07, 0.035},   // arm abduction, rad
      {0.020, 0.033, 0.006}, // hip sway, m
      {0.07, 0.12, 0.028},   // pelvis rotation, rad
      {0.06, 0.095, 0.022},  // pelvis obliquity, rad
      {0.10, 0.06, 0.022},   // shoulder sway, rad
      {0.05, 0.06, 0.03},    // vertical bob, rad
      {0.06, 0.04, 0.025},   // trunk lean, rad
  }};
  return p;
}

// Human-range bounds applied after drawing (keeps every joint plausible).
const std::array<std::pair<double, double>, 12>& style_bounds() {
  static const std::array<std::pair<double, double>, 12> b = {{
      {1.6, 2.1}, {0.8, 1.15}, {0.85, 1.15}, {0.15, 0.6}, {0.1, 0.6}, {0.02, 0.22},
      {0.008, 0.05}, {0.02, 0.2}, {0.02, 0.15}, {0.02, 0.16}, {0.0, 0.14}, {0.0, 0.12},
  }};
  return b;
}

// Unit direction from the male to the female group mean, each entry in units
// of its individual spread (the means are about 5.2 spreads apart).
std::vector<double> group_axis() {
  const auto& priors = style_priors();
  std::vector<double> axis(priors.size());
  double norm = 0;
  for (size_t k = 0; k < priors.size(); ++k) {
    axis[k] = (priors[k].female - priors[k].male) / priors[k].spread;
    norm += axis[k] * axis[k];
  }
  for (double& a : axis) a /= std::sqrt(norm);
  return axis;
}

// Individual variation along the group axis is capped at this many spreads,
// so only the designated walkers cross toward the other group (unbounded, M1
// of default21 drew 2.8 spreads toward the female mean).
constexpr double kAxisCap = 1.5;

// A walker's individual deviation, in spreads: one truncated normal per
// entry, its component along the group axis capped at ±kAxisCap.
std::vector<double> individual_deviation(SplitMix64& rng, const std::vector<double>& axis) {
  std::vector<double> z(axis.size());
  double along = 0;
  for (size_t k = 0; k < z.size(); ++k) along += axis[k] * (z[k] = rng.normal());
  const double excess = along - std::clamp(along, -kAxisCap, kAxisCap);
  for (size_t k = 0; k < z.size(); ++k) z[k] -= excess * axis[k];
  return z;
}

}  // namespace

std::vector<double> GaitStyle::to_vector() const {
  return {cadence, stride, knee_flexion, arm_swing, elbow_flexion, arm_abduction,
          hip_sway, pelvis_rotation, pelvis_obliquity, shoulder_sway, vertical_bob, trunk_lean};
}

GaitStyle GaitStyle::from_vector(const std::vector<double>& v) {
  GaitStyle s;
  if (v.size() != gait_style_names().size()) return s;
  s.cadence = v[0]; s.stride = v[1]; s.knee_flexion = v[2]; s.arm_swing = v[3];
  s.elbow_flexion = v[4]; s.arm_abduction = v[5]; s.hip_sway = v[6]; s.pelvis_rotation = v[7];
  s.pelvis_obliquity = v[8]; s.shoulder_sway = v[9]; s.vertical_bob = v[10]; s.trunk_lean = v[11];
  return s;
}

const std::vector<std::string>& gait_style_names() {
  static const std::vector<std::string> names = {
      "cadence", "stride", "knee_flexion", "arm_swing", "elbow_flexion", "arm_abduction",
      "hip_sway", "pelvis_rotation", "pelvis_obliquity", "shoulder_sway", "vertical_bob", "trunk_lean"};
  return names;
}

double lowest_foot_point(const Skeleton& skeleton, const Pose& pose) {
  using namespace mannequin_joint;
  // Forward kinematics of the toes' chains alone (9 of the 21 joints; the
  // generator calls this for every frame): the same values for those joints.
  const int n = skeleton.joint_count();
  std::vector<char> chains(n, 0);
  for (int toe : {toe_l, toe_r})
    for (int j = toe; j >= 0; j = skeleton.parents[j]) chains[j] = 1;
  const GlobalPose g = forward_kinematics(skeleton, pose, chains);
  double lowest = 1e300;
  for (int toe : {toe_l, toe_r}) {
    const int foot = skeleton.parents[toe];
    const Vec3 toe_end = g.positions[toe] + g.rotations[toe] * skeleton.end_offsets[toe];
    lowest = std::min({lowest, g.positions[foot].y(), g.positions[toe].y(), toe_end.y()});
  }
  return lowest;
}

Clip generate_gait_loop(const GaitStyle& style, double frame_rate) {
  Clip clip;
  clip.skeleton = mannequin_skeleton();
  clip.frame_rate = frame_rate;
  // Two steps per gait cycle; whole frames so the loop closes exactly.
  const int n = std::max(2, int(std::lround(frame_rate * 2.0 / style.cadence)));
  // The rest pose's lowest foot point (toe joint, 2 cm: the sole's thickness)
  // is the contact height every frame is brought back to.
  Pose rest;
  rest.local_rotations.assign(clip.skeleton.joint_count(), Quat::Identity());
  rest.root_translation.y() = mannequin_pelvis_height();
  const double contact = lowest_foot_point(clip.skeleton, rest);
  clip.frames.reserve(n);
  for (int k = 0; k < n; ++k) {
    Pose p = pose_at(style, double(k) / n);
    // Contact solve: lift or lower the pelvis so the lowest point of either
    // foot sits at the contact height (no sinking, stance foot on the floor).
    p.root_translation.y() = contact - lowest_foot_point(clip.skeleton, p);
    clip.frames.push_back(std::move(p));
  }
  return clip;
}

std::vector<WalkerDraw> default21_styles(uint64_t seed) {
  SplitMix64 rng{seed};
  const auto& priors = style_priors();
  const auto& bounds = style_bounds();
  const std::vector<double> axis = group_axis();
  std::vector<WalkerDraw> out;
  for (int i = 0; i < 21; ++i) {
    const bool male = i < 14;
    WalkerDraw d;
    d.id = male ? "M" + std::to_string(i + 1) : "F" + std::to_string(i - 13);
    d.label = male ? "male" : "female";
    // Like the paper's F1 and M14, one walker of each group walks like the
    // other group, so the observer places them against their label. Their
    // individual spread is halved so their own draw cannot undo the move
    // (with 70 % and the full spread, M14 stayed nearer the male walkers).
    const bool ambiguous = d.id == "M14" || d.id == "F1";
    d.ambiguity = ambiguous ? 0.9 : 0.0;
    d.spread = ambiguous ? 0.5 : 1.0;
    const std::vector<double> z = individual_deviation(rng, axis);
    std::vector<double> v(priors.size());
    for (size_t k = 0; k < priors.size(); ++k) {
      const double own = male ? priors[k].male : priors[k].female;
      const double other = male ? priors[k].female : priors[k].male;
      const double value = own + d.ambiguity * (other - own) + d.spread * priors[k].spread * z[k];
      // Rounded so the stored style is exactly what generated the frames.
      v[k] = std::round(std::clamp(value, bounds[k].first, bounds[k].second) * 1e5) / 1e5;
    }
    d.style = GaitStyle::from_vector(v);
    out.push_back(std::move(d));
  }
  return out;
}

bool is_builtin_set_name(const std::string& name) { return name == "default21"; }

Result<StimulusSet> builtin_stimulus_set(const std::string& name) {
  if (!is_builtin_set_name(name))
    return InputError{name, "", "unknown built-in stimulus set (built-in sets: default21)"};
  StimulusSet set;
  set.name = name;
  set.style_names = gait_style_names();
  const auto draws = default21_styles(kDefault21Seed);
  // The loops are independent: generated on every core (this is most of a
  // short headless session's start-up). Each is the same on any number of
  // threads, so the set's hash is too.
  std::vector<Clip> loops(draws.size());
  std::vector<double> seams(draws.size());
  parallel_for(static_cast<int>(draws.size()), default_threads(), [&](int i, int) {
    loops[i] = generate_gait_loop(draws[i].style, 120.0);
    seams[i] = seam_error(loops[i]);
  });
  for (size_t i = 0; i < draws.size(); ++i) {
    const WalkerDraw& d = draws[i];
    Walker w;
    w.id = d.id;
    w.label = d.label;
    w.style = d.style.to_vector();
    w.loop = std::move(loops[i]);
    w.period = w.loop.frame_count() / w.loop.frame_rate;
    w.seam_error = seams[i];
    nlohmann::json style = nlohmann::json::object();
    for (size_t k = 0; k < w.style.size(); ++k) style[set.style_names[k]] = w.style[k];
    const nlohmann::json source = {
        {"generator",
         {{"name", "plm-procedural-gait"}, {"version", 2}, {"set", name},
          {"seed", kDefault21Seed}, {"index", i}, {"group", d.label},
          {"ambiguity", d.ambiguity}, {"spread", d.spread}, {"frame_rate", 120.0}, {"style", style}}}};
    w.source = source.dump();
    set.walkers.push_back(std::move(w));
  }
  set.hash = compute_stimulus_set_hash(set);
  return set;
}

bool names_builtin_set(const std::string& path_or_builtin) {
  return is_builtin_set_name(path_or_builtin) && !std::filesystem::exists(path_or_builtin);
}

Result<StimulusSet> open_stimulus_set(const std::string& path_or_builtin) {
  if (names_builtin_set(path_or_builtin)) return builtin_stimulus_set(path_or_builtin);
  return load_stimulus_set(path_or_builtin);
}

}  // namespace plm
