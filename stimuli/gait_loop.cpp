#include "stimuli/input_file.h"
#include "stimuli/gait_loop.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "stimuli/forward_kinematics.h"
#include "stimuli/motion_map.h"

namespace plm {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Memory the lag table may take: a 20-minute take at 120 Hz with the default range needs 400 MiB.
constexpr double kMaxLagTableMiB = 1024;

double wrap_angle(double a) { return std::atan2(std::sin(a), std::cos(a)); }

// Numbers in messages: fixed digits (stimuli/input_file.h).
using plm::fixed_digits;
std::string fmt(double v, int digits = 2) { return fixed_digits(v, digits); }

// Pose at a fractional frame index of a non-looping clip, clamped to its ends:
// rotations slerped, root translation lerped.
Pose sample_frame(const Clip& clip, double f) {
  const int n = clip.frame_count();
  f = std::clamp(f, 0.0, static_cast<double>(n - 1));
  const int i0 = std::min(n - 1, static_cast<int>(std::floor(f)));
  const int i1 = std::min(n - 1, i0 + 1);
  const double a = f - i0;
  const Pose& p0 = clip.frames[i0];
  const Pose& p1 = clip.frames[i1];
  if (a == 0.0) return p0;
  Pose out;
  out.root_translation = (1 - a) * p0.root_translation + a * p1.root_translation;
  out.local_rotations.resize(p0.local_rotations.size());
  for (size_t j = 0; j < p0.local_rotations.size(); ++j)
    out.local_rotations[j] = slerp_shortest(p0.local_rotations[j], p1.local_rotations[j], a);
  return out;
}

// Blend of two poses on one skeleton, w = weight of b.
Pose blend(const Pose& a, const Pose& b, double w) {
  Pose out;
  out.root_translation = (1 - w) * a.root_translation + w * b.root_translation;
  out.local_rotations.resize(a.local_rotations.size());
  for (size_t j = 0; j < a.local_rotations.size(); ++j)
    out.local_rotations[j] = slerp_shortest(a.local_rotations[j], b.local_rotations[j], w);
  return out;
}

// A rigid motion of the ground plane: x' = R_y(yaw) x + t (t.y() == 0).
struct GroundMotion {
  double yaw = 0.0;
  Vec3 t = Vec3::Zero();
};

// Moves a whole pose by a ground motion (root position and root rotation).
Pose apply(const Skeleton& skeleton, const GroundMotion& m, Pose p) {
  const Quat r = axis_angle(Vec3::UnitY(), m.yaw);
  const Vec3 g = skeleton.offsets[0] + p.root_translation;
  p.root_translation = r * g + m.t - skeleton.offsets[0];
  p.local_rotations[0] = (r * p.local_rotations[0]).normalized();
  return p;
}

// m^alpha: the screw motion that, applied 1/alpha times, gives m (rotation about the fixed
// point of m; a pure translation when m does not turn).
GroundMotion power(const GroundMotion& m, double alpha) {
  GroundMotion out;
  out.yaw = alpha * m.yaw;
  if (std::abs(m.yaw) < 1e-9) {
    out.t = alpha * m.t;
    return out;
  }
  // Fixed point c of x -> R x + t in the ground plane: (I - R) c = t.
  const Eigen::Matrix3d R = axis_angle(Vec3::UnitY(), m.yaw).toRotationMatrix();
  Eigen::Matrix2d A;
  A << 1 - R(0, 0), -R(0, 2), -R(2, 0), 1 - R(2, 2);
  const Eigen::Vector2d c2 = A.fullPivLu().solve(Eigen::Vector2d(m.t.x(), m.t.z()));
  const Vec3 c(c2.x(), 0, c2.y());
  const Eigen::Matrix3d Ra = axis_angle(Vec3::UnitY(), out.yaw).toRotationMatrix();
  out.t = c - Ra * c;
  out.t.y() = 0;
  return out;
}

double root_heading(const Pose& p) { return heading_of(p.local_rotations[0]); }

// D(i, L) = feature distance of frames i and i+L for 1 <= L <= max_lag; NaN past the clip.
struct LagTable {
  Eigen::MatrixXd d;  // (max_lag + 1) by #F
  int max_lag = 0;
  double at(int i, int lag) const { return d(lag, i); }
  // Linear in the lag between whole frames.
  double at(int i, double lag) const {
    const int l0 = static_cast<int>(std::floor(lag));
    const double a = lag - l0;
    if (a == 0.0) return d(l0, i);
    return (1 - a) * d(l0, i) + a * d(l0 + 1, i);
  }
};

LagTable lag_table(const Eigen::MatrixXd& X, int first, int last, int max_lag) {
  LagTable t;
  t.max_lag = max_lag;
  t.d = Eigen::MatrixXd::Constant(max_lag + 1, X.cols(), kNaN);
  for (int i = first; i <= last; ++i) {
    t.d(0, i) = 0.0;
    for (int L = 1; L <= max_lag && i + L <= last; ++L) t.d(L, i) = feature_distance(X, i, X, i + L);
  }
  return t;
}

// Mean of D(i, L) over i in [first, last_i] (the valley profile of a stretch).
double mean_over(const LagTable& t, int first, int last_i, int lag) {
  double s = 0.0;
  int n = 0;
  for (int i = first; i <= last_i; ++i) {
    const double v = t.at(i, lag);
    if (std::isfinite(v)) s += v, ++n;
  }
  return n ? s / n : kNaN;
}

struct PeriodEstimate {
  double frames = 0;   // sub-frame
  double depth = 0;    // mean distance at the valley, metres
  double contrast = 0; // valley depth / distance at half the period (small = clean valley)
  double half = 0;     // mean distance at half the period: how much the body moves, metres
};

// Period of the stretch [first, last]: the lowest valley of the lag profile c(L) between lo and
// hi frames that is a full gait cycle. A full cycle's multiples are valleys too; the deepest valley
// is replaced by the valley at 1/2 or 1/3 of its lag when that one is nearly as deep. A half
// stride (mirror pose: left and right swapped) is no valley of per-joint positions, so it is not
// mistaken for the cycle.
std::optional<PeriodEstimate> estimate_period(const LagTable& t, int first, int last, int lo, int hi) {
  hi = std::min({hi, t.max_lag - 1, last - first - 2});
  lo = std::max(lo, 2);
  if (hi <= lo) return std::nullopt;
  std::vector<double> c(hi + 2, kNaN);
  for (int L = 1; L <= hi + 1; ++L) c[L] = mean_over(t, first, last - L, L);
  std::vector<int> minima;
  for (int L = lo; L <= hi; ++L)
    if (c[L] <= c[L - 1] && c[L] <= c[L + 1]) minima.push_back(L);
  if (minima.empty()) return std::nullopt;
  int best = *std::min_element(minima.begin(), minima.end(), [&](int a, int b) { return c[a] < c[b]; });
  // Prefer the fundamental: a valley at best/m (m = 2, 3) nearly as deep as the deepest one.
  for (bool changed = true; changed;) {
    changed = false;
    const double peak = *std::max_element(c.begin() + 1, c.begin() + best + 1);
    for (int m : {3, 2}) {
      const double target = static_cast<double>(best) / m;
      for (int L : minima) {
        if (std::abs(L - target) > 0.1 * target + 1 || L >= best) continue;
        if (c[L] <= c[best] + 0.25 * (peak - c[best])) {
          best = L;
          changed = true;
          break;
        }
      }
      if (changed) break;
    }
  }
  // Sub-frame: parabola through the valley and its neighbours, on one common set of pairs.
  const int end_i = last - best - 1;
  const double cm = mean_over(t, first, end_i, best - 1), c0 = mean_over(t, first, end_i, best),
               cp = mean_over(t, first, end_i, best + 1);
  const double curv = cm - 2 * c0 + cp;
  double delta = curv > 0 ? 0.5 * (cm - cp) / curv : 0.0;
  delta = std::clamp(delta, -0.5, 0.5);
  PeriodEstimate e;
  e.frames = best + delta;
  e.depth = c0 - 0.25 * (cm - cp) * delta;
  const double half = c[std::max(1, static_cast<int>(std::lround(best / 2.0)))];
  e.contrast = half > 0 ? e.depth / half : 1.0;
  e.half = half;
  return e;
}

// The lowest point of the lag profile in the search range: lag (frames) and mean distance.
std::pair<int, double> lowest_lag(const LagTable& t, int first, int last, int lo, int hi) {
  hi = std::min({hi, t.max_lag, last - first - 1});
  std::pair<int, double> best{-1, kNaN};
  for (int L = std::max(lo, 1); L <= hi; ++L) {
    const double c = mean_over(t, first, last - L, L);
    if (std::isfinite(c) && (best.first < 0 || c < best.second)) best = {L, c};
  }
  return best;
}

// What a refusal found, so a user can tell a too-narrow range from motion that does not
// repeat: the profile's lowest point, and a hint when it still falls at the range's end.
// With only_at_end, nothing unless the profile is lowest at the range's end.
std::string describe_profile(const LagTable& t, int first, int last, int lo, int hi, double fps,
                             bool only_at_end = false) {
  const auto [lag, depth] = lowest_lag(t, first, last, lo, hi);
  if (only_at_end && lag != hi) return "";
  if (lag < 0) return "no lag in the range fits in the clip";
  std::string s = "the lag profile is lowest at " + fmt(lag / fps) + " s, " + fmt(depth, 3) + " m";
  if (lag == hi) s += ", still falling at the end of the range: the cycle may be longer (widen period_range)";
  return s;
}

}  // namespace

Clip to_walk_in_place(const Clip& loop) {
  Clip out = loop;
  const int n = loop.frame_count();
  if (n < 3 || loop.skeleton.joint_count() == 0) return out;
  const Vec3 off = loop.skeleton.offsets[0];
  std::vector<Vec3> g(n);
  for (int k = 0; k < n; ++k) g[k] = off + loop.frames[k].root_translation;
  // Mean progression per frame v: the slope that closes the loop, i.e. makes the step across the
  // wrap equal to the mean of its neighbouring steps (exact to third order for periodic motion
  // plus a linear trend; a plain least-squares slope over one cycle is biased by the sway).
  Vec3 v = (g[n - 1] - g[0] + 0.5 * ((g[1] - g[0]) + (g[n - 1] - g[n - 2]))) / n;
  v.y() = 0;
  for (int k = 0; k < n; ++k) g[k] -= v * k;
  // Mean heading (circular mean of the root's yaw) turned to face +Z.
  double sx = 0, sz = 0;
  for (const Pose& p : loop.frames) sx += std::sin(root_heading(p)), sz += std::cos(root_heading(p));
  const double mean_heading = std::atan2(sx, sz);
  const Quat unturn = axis_angle(Vec3::UnitY(), -mean_heading);
  Vec3 centre = Vec3::Zero();
  for (int k = 0; k < n; ++k) {
    g[k] = unturn * g[k];
    centre += g[k];
  }
  centre /= n;
  centre.y() = 0;  // vertical bob stays as captured
  for (int k = 0; k < n; ++k) {
    out.frames[k].root_translation = g[k] - centre - off;
    out.frames[k].local_rotations[0] = (unturn * loop.frames[k].local_rotations[0]).normalized();
  }
  return out;
}

namespace {

// Global joint positions (FK, root included) of a loop, and its median
// frame step (the mean joint displacement from one frame to the next, metres).
struct LoopSteps {
  std::vector<std::vector<Vec3>> P;
  double median = 0;
};

LoopSteps loop_steps(const Clip& loop) {
  const int n = loop.frame_count();
  LoopSteps s{global_positions(loop), 0.0};
  const size_t J = s.P[0].size();
  if (J == 0) return s;
  std::vector<double> steps;
  for (int k = 0; k + 1 < n; ++k) {
    double d = 0;
    for (size_t j = 0; j < J; ++j) d += (s.P[k + 1][j] - s.P[k][j]).norm();
    steps.push_back(d / J);
  }
  std::nth_element(steps.begin(), steps.begin() + steps.size() / 2, steps.end());
  s.median = steps[steps.size() / 2];
  return s;
}

// The jump at step k -> k+1 over the median step: the step minus what the
// neighbouring steps predict (their mean), so smooth motion scores ~0 and a
// pose discontinuity of one median step scores 1.
double jump_ratio(const LoopSteps& s, int k) {
  const int n = static_cast<int>(s.P.size());
  const size_t J = s.P[0].size();
  if (J == 0) return 0.0;
  const auto& P = s.P;
  const int a = (k + n - 1) % n, b = k, c = (k + 1) % n, d = (k + 2) % n;
  double jump = 0;
  for (size_t j = 0; j < J; ++j) {
    const Vec3 across = P[c][j] - P[b][j];
    const Vec3 around = 0.5 * ((P[b][j] - P[a][j]) + (P[d][j] - P[c][j]));
    jump += (across - around).norm();
  }
  jump /= J;
  return s.median <= 1e-12 ? (jump <= 1e-12 ? 0.0 : std::numeric_limits<double>::infinity()) : jump / s.median;
}

}  // namespace

double seam_error(const Clip& loop) {
  const int n = loop.frame_count();
  if (n < 4) return std::numeric_limits<double>::infinity();
  // The step across the wrap: last frame -> frame 0.
  return jump_ratio(loop_steps(loop), n - 1);
}

LoopJump largest_jump(const Clip& loop) {
  const int n = loop.frame_count();
  if (n < 4) return {std::numeric_limits<double>::infinity(), 0};
  const LoopSteps s = loop_steps(loop);
  std::vector<double> r(n);
  for (int k = 0; k < n; ++k) r[k] = jump_ratio(s, k);
  const int k = static_cast<int>(std::max_element(r.begin(), r.end()) - r.begin());
  return {r[k], k};
}

static std::string edge_hint(const std::string& s) { return s.empty() ? s : "; " + s; }

Result<GaitLoop> make_gait_loop(const Clip& clip, const GaitLoopOptions& options) {
  const int N = clip.frame_count();
  const double fps = clip.frame_rate;
  auto refuse = [](const std::string& where, const std::string& msg) { return InputError{"", where, msg}; };
  auto frames_label = [&](int a, int b) {
    const int base = options.frame_number_base;
    return "frames " + std::to_string(a < 0 ? a : a + base) + ".." + std::to_string(b < 0 ? b : b + base);
  };
  if (!(fps > 0)) return refuse("", "frame rate must be positive");
  if (clip.skeleton.joint_count() == 0) return refuse("", "clip has no joints");
  if (N < 4) return refuse("", "clip has " + std::to_string(N) + " frames, too few for a gait cycle");
  if (!(options.blend_fraction >= 0 && options.blend_fraction < 1))
    return refuse("", "blend fraction must lie in [0, 1)");
  if (!(options.min_period_s > 0 && options.max_period_s > options.min_period_s))
    return refuse("", "gait period search range is empty");

  // The range to search: the hand-given stretch, or the whole clip.
  const bool by_hand = options.first_frame >= 0 || options.last_frame >= 0;
  const int r0 = std::max(0, options.first_frame);
  const int r1 = options.last_frame >= 0 ? options.last_frame : N - 1;
  if (r0 >= N || r1 >= N || r1 <= r0)
    return refuse(frames_label(options.first_frame, options.last_frame),
                  "frame range is outside the clip's " + std::to_string(N) + " frames");

  // Lags in frames, bounded by the clip: an absurd frame rate must not size the tables.
  const int lo = static_cast<int>(std::min<double>(std::ceil(options.min_period_s * fps), N + 1.0));
  const int hi = static_cast<int>(std::min<double>(std::floor(options.max_period_s * fps), N));
  // The lag table holds a distance per frame and lag; bound it, so a long take at a high rate
  // is refused with a hint instead of exhausting memory.
  const int max_lag = std::min(hi + 2, r1 - r0);
  const double table_mib = 8.0 * (max_lag + 1.0) * N / (1 << 20);
  if (table_mib > kMaxLagTableMiB)
    return refuse(frames_label(r0, r1), "the gait search over " + std::to_string(N) + " frames at " + fmt(fps, 0) +
                                            " Hz would take " + fmt(table_mib, 0) + " MiB, more than " +
                                            fmt(kMaxLagTableMiB, 0) + ": give a shorter frame range (last_frame)");
  const Eigen::MatrixXd X = pose_features(clip);
  const LagTable table = lag_table(X, r0, r1, max_lag);

  const std::string span = frames_label(r0, r1);
  auto coarse = estimate_period(table, r0, r1, lo, hi);
  if (!by_hand && (!coarse || coarse->contrast > 0.5)) {
    // Mostly not walking (long stands, a kick, a crouch): look for the cleanest valley in
    // windows of 1.5 times the longest period instead of over the whole take.
    // Only windows where the body moves about as much as in the liveliest one count, so a
    // stand (which repeats trivially) does not win.
    const int window = static_cast<int>(1.5 * hi);
    std::vector<PeriodEstimate> found;
    double most = 0;
    for (int w0 = r0; w0 + lo + 2 < r1; w0 += std::max(1, lo / 2))
      if (auto e = estimate_period(table, w0, std::min(r1, w0 + window), lo, hi)) {
        found.push_back(*e);
        most = std::max(most, e->half);
      }
    for (const PeriodEstimate& e : found)
      if (e.half >= 0.5 * most && (!coarse || e.contrast < coarse->contrast)) coarse = e;
  }
  if (!coarse)
    return refuse(span, "no gait cycle between " + fmt(options.min_period_s) + " and " +
                            fmt(options.max_period_s) + " s: the clip is shorter than one cycle or does not repeat (" +
                            describe_profile(table, r0, r1, lo, hi, fps) + ")");
  const int P0 = static_cast<int>(std::lround(coarse->frames));
  const int H0 = std::max(1, static_cast<int>(std::lround(coarse->frames / 2)));
  const int tol = std::max(1, static_cast<int>(std::lround(0.03 * P0)));

  int first = r0, last = r1;
  if (!by_hand) {
    // Per-frame steadiness for pairs (i, i+P): how well the pose repeats one cycle later (the valley
    // depth there, allowing a small local change of cadence), against how far it moves in half a
    // cycle (zero while standing), and how much the heading turns in a cycle.
    std::vector<double> rep(N, kNaN), mot(N, kNaN), turn(N, kNaN);
    std::vector<double> heading(N);
    for (int i = 0; i < N; ++i) heading[i] = root_heading(clip.frames[i]);
    std::vector<double> mots;
    for (int i = r0; i + P0 + tol <= r1; ++i) {
      double best = std::numeric_limits<double>::infinity();
      for (int L = P0 - tol; L <= P0 + tol; ++L)
        if (L <= table.max_lag) best = std::min(best, table.at(i, L));
      rep[i] = best;
      mot[i] = table.at(i, H0);
      turn[i] = std::abs(wrap_angle(heading[i + P0] - heading[i]));
      mots.push_back(mot[i]);
    }
    if (mots.empty()) return refuse(span, "clip is shorter than one gait cycle");
    std::sort(mots.begin(), mots.end());
    const double mot_ref = mots[static_cast<size_t>(0.9 * (mots.size() - 1))];
    auto good = [&](int i) {
      return std::isfinite(rep[i]) && mot[i] >= 0.35 * mot_ref && rep[i] <= 0.5 * mot[i] && turn[i] <= 0.35;
    };
    // Longest run of good pairs (gaps up to a tenth of a cycle bridged); it covers [a, b + P].
    int best_a = -1, best_b = -1;
    for (int i = r0; i + P0 + tol <= r1;) {
      if (!good(i)) { ++i; continue; }
      int a = i, b = i, gap = 0;
      for (int j = i + 1; j + P0 + tol <= r1; ++j) {
        if (good(j)) b = j, gap = 0;
        else if (++gap > std::max(1, P0 / 10)) break;
      }
      if (best_a < 0 || b - a > best_b - best_a) best_a = a, best_b = b;
      i = b + 1;
    }
    if (best_a < 0)
      return refuse(span, "no steady walking: the pose never repeats one gait cycle (the valley at " +
                              fmt(P0 / fps) + " s, " + fmt(coarse->depth, 3) +
                              " m) later while moving and heading straight");
    first = best_a;
    last = std::min(r1, best_b + P0 + tol);
  }

  // The period of the stretch itself, near the coarse one.
  auto fine = estimate_period(table, first, last, std::max(lo, P0 - 3 * tol - 1), std::min(hi, P0 + 3 * tol + 1));
  const PeriodEstimate est = fine ? *fine : *coarse;
  const double P = est.frames;
  if (est.contrast > 0.6)
    return refuse(span, "no clear gait cycle between " + fmt(options.min_period_s) + " and " +
                            fmt(options.max_period_s) + " s: the best valley of the motion map, at " + fmt(P / fps) +
                            " s, is " + fmt(est.depth, 3) + " m deep, " + fmt(100 * est.contrast, 0) +
                            "% of the half-cycle distance (" + fmt(est.half, 3) + " m)" +
                            edge_hint(describe_profile(table, r0, r1, lo, hi, fps, true)));
  const double B = options.blend_fraction * P;
  const std::string stretch = frames_label(first, last);
  if (last - first < P + B)
    return refuse(stretch, "steady walking holds " + fmt((last - first) / P) + " gait cycles of " + fmt(P / fps) +
                               " s; a loop needs one cycle plus the blend window (" + fmt(1 + options.blend_fraction) +
                               " cycles)");

  // Start S: frame 0 of the loop. The loop shows frames [S, S+P) and cross-fades its end into the
  // period before it, [S-B, S), so S is where the valley is lowest over the blend window.
  const int s_lo = static_cast<int>(std::ceil(first + B));
  const int s_hi = static_cast<int>(std::floor(last - P - 1e-9));
  int S = s_lo;
  double best_cost = std::numeric_limits<double>::infinity();
  for (int s = s_lo; s <= s_hi; ++s) {
    double cost = 0;
    int m = 0;
    for (int i = static_cast<int>(std::floor(s - B)); i <= s; ++i) {
      if (i < first || i + std::ceil(P) > last) continue;
      cost += table.at(i, P), ++m;
    }
    if (m && cost / m < best_cost) best_cost = cost / m, S = s;
  }

  // Ground motion T carrying the previous period onto the current one (one stride forward, plus
  // any small turn), from the pairs in the blend window.
  GroundMotion T;
  {
    double sy = 0, cy = 0;
    std::vector<std::pair<Vec3, Vec3>> pairs;
    for (int i = static_cast<int>(std::floor(S - B)); i <= S; ++i) {
      if (i < first) continue;
      const Pose a = sample_frame(clip, i), b = sample_frame(clip, i + P);
      const double d = wrap_angle(root_heading(b) - root_heading(a));
      sy += std::sin(d), cy += std::cos(d);
      pairs.emplace_back(clip.skeleton.offsets[0] + a.root_translation, clip.skeleton.offsets[0] + b.root_translation);
    }
    T.yaw = std::atan2(sy, cy);
    const Quat r = axis_angle(Vec3::UnitY(), T.yaw);
    for (const auto& [a, b] : pairs) T.t += b - r * a;
    T.t /= static_cast<double>(pairs.size());
    T.t.y() = 0;
  }

  // Resample one cycle to n = round(P) frames at uniform phase; the frame rate becomes n / period
  // so the period stays exact (the rate changes by at most half a frame per cycle).
  const int n = std::max(4, static_cast<int>(std::lround(P)));
  GaitLoop out;
  out.loop.skeleton = clip.skeleton;
  out.loop.frame_rate = fps * n / P;
  out.loop.frames.resize(n);
  for (int k = 0; k < n; ++k) {
    const double t = k * P / n;
    Pose pose = sample_frame(clip, S + t);
    if (B > 0 && t > P - B) {
      // Cross-fade (smoothstep) into the previous period moved forward by T, so the end of the
      // loop arrives at T(frame 0).
      const double u = (t - (P - B)) / B;
      const double w = u * u * (3 - 2 * u);
      pose = blend(pose, apply(clip.skeleton, T, sample_frame(clip, S + t - P)), w);
    }
    // Undo the fraction t/P of one period's ground motion, so frame n would be frame 0 again.
    out.loop.frames[k] = apply(clip.skeleton, power(T, -t / P), pose);
  }
  out.loop = to_walk_in_place(out.loop);
  out.period_frames = P;
  out.period_s = P / fps;
  out.start_frame = S;
  out.stretch_first = first;
  out.stretch_last = last;
  out.seam_error = seam_error(out.loop);
  return out;
}

}  // namespace plm
