#include "stimuli/stimulus_info.h"

#include <cstdio>
#include <filesystem>
#include <limits>
#include <optional>
#include <system_error>

#include "stimuli/bake.h"
#include "stimuli/gait_loop.h"
#include "stimuli/motion_map.h"

namespace plm {

std::string format_stimulus_set_info(const StimulusSet& set) {
  std::string out;
  char line[256];
  out += "set: " + set.name + "\n";
  out += "hash: " + compute_stimulus_set_hash(set) + "\n";
  out += "walkers: " + std::to_string(set.walkers.size()) + "\n";
  std::snprintf(line, sizeof line, "%-10s %-10s %9s %7s %6s %11s %9s %7s\n", "id", "label", "period_s", "frames", "fps",
                "seam_error", "max_jump", "at");
  out += line;
  for (const Walker& w : set.walkers) {
    const LoopJump jump = largest_jump(w.loop);
    std::snprintf(line, sizeof line, "%-10s %-10s %9.3f %7d %6g %11.2f %9.2f %7d\n", w.id.c_str(),
                  w.label.empty() ? "-" : w.label.c_str(), w.period, w.loop.frame_count(), w.loop.frame_rate,
                  w.seam_error, jump.ratio, jump.step);
    out += line;
  }
  return out;
}

std::vector<InputError> stimulus_set_warnings(const StimulusSet& set, const std::string& file) {
  std::vector<InputError> out;
  for (const Walker& w : set.walkers) {
    const LoopJump jump = largest_jump(w.loop);
    if (!(jump.ratio > kJumpWarning)) continue;
    char text[320];
    std::snprintf(text, sizeof text,
                  "warning: the largest frame-to-frame jump, loop frame %d to %d, is %.1f times the median step "
                  "(above %.0f): probably a glitch of the source; check its motion map or bake another stretch "
                  "(first_frame, last_frame)",
                  jump.step, (jump.step + 1) % w.loop.frame_count(), jump.ratio, kJumpWarning);
    out.push_back(InputError{file, "walker " + printable(w.id), text});
  }
  return out;
}

Result<TakeOptions> parse_take_options(const TakeOptionText& t) {
  TakeOptions o;
  const auto u = parse_length_unit(t.units);
  if (!u) return InputError{"plm-stimuli", "--units", "unknown units '" + printable(t.units.substr(0, 40)) + "' (expected auto, cm, m, in or cmu)"};
  o.bvh.units = *u;
  if (t.up != "y" && t.up != "z" && t.up != "Y" && t.up != "Z") return InputError{"plm-stimuli", "--up", "expected y or z"};
  o.bvh.up = (t.up == "z" || t.up == "Z") ? UpAxis::z : UpAxis::y;
  if (t.first_frame < 0) return InputError{"plm-stimuli", "--first-frame", "expected an integer >= 0"};
  if (t.last_frame < -1) return InputError{"plm-stimuli", "--last-frame", "expected an integer >= 0, or -1 for the last frame"};
  if (t.last_frame >= 0 && t.last_frame < t.first_frame) return InputError{"plm-stimuli", "--last-frame", "is before --first-frame"};
  o.bvh.first_frame = t.first_frame;
  o.bvh.last_frame = t.last_frame;
  o.gait.frame_number_base = t.first_frame;
  o.joint_map_path = t.joint_map;
  if (!t.period_range.empty()) {
    // The manifest's bounds: gait cycles from a run (0.4 s) to a shuffle of a few seconds.
    const auto& p = t.period_range;
    if (p.size() != 2 || !(p[0] >= 0.2 && p[0] < p[1] && p[1] <= 10.0))
      return InputError{"plm-stimuli", "--period-range", "expected LO HI seconds with 0.2 <= LO < HI <= 10"};
    o.gait.min_period_s = p[0];
    o.gait.max_period_s = p[1];
  }
  return o;
}

namespace {

// A take too long to draw: a map is frames² distances.
std::optional<InputError> too_long_for_a_map(const Clip& c, const std::string& what) {
  if (c.frame_count() <= kMaxMotionMapFrames) return std::nullopt;
  return InputError{what, "", "take has " + std::to_string(c.frame_count()) + " frames; a motion map draws at most " +
                                  std::to_string(kMaxMotionMapFrames) +
                                  " (choose a stretch with --first-frame and --last-frame)"};
}

Result<Clip> take_clip(const std::string& path, const TakeOptions& o) {
  if (!o.joint_map_path.empty())
    if (auto s = check_input_file(o.joint_map_path, "joint map file"); !s) return s.error();
  auto c = import_walk_on_mannequin(path, o.bvh, o.joint_map_path);
  if (!c) return c.error();
  if (auto e = too_long_for_a_map(*c, path)) return *e;
  return std::move(*c);
}

}  // namespace

Result<Clip> motion_map_clip(const std::string& what, const StimulusSet* set, const TakeOptions& options) {
  namespace fs = std::filesystem;
  std::error_code ec;
  // Anything at that path (a directory, a FIFO, a symlink loop) is taken as the file meant, so
  // the importer says what it is; the walker id wins only over a non-file.
  const bool exists = fs::exists(fs::symlink_status(what, ec));
  const Walker* w = set ? set->find(what) : nullptr;
  if (exists && !(w && !fs::is_regular_file(fs::status(what, ec)))) return take_clip(what, options);
  if (!set) return InputError{what, "", "no such BVH file (or give --stimuli SET to name a walker)"};
  if (!w) return InputError{what, "", "neither a BVH file nor a walker of set '" + set->name + "'"};
  // Two cycles of the loop, so the valley one period off the diagonal shows.
  Clip c = w->loop;
  c.frames.insert(c.frames.end(), w->loop.frames.begin(), w->loop.frames.end());
  return c;
}

namespace {

// Diagonal offset o (column j = row i + o) of the lowest mean map value over
// at least half the shorter clip: where the two motions line up best.
double best_blend_offset(const Eigen::MatrixXd& m) {
  const Eigen::Index na = m.rows(), nb = m.cols();
  const Eigen::Index need = std::max<Eigen::Index>(1, std::min(na, nb) / 2);
  double best = std::numeric_limits<double>::infinity();
  Eigen::Index best_o = 0;
  for (Eigen::Index o = -(na - need); o <= nb - need; ++o) {
    double sum = 0;
    Eigen::Index count = 0;
    for (Eigen::Index i = std::max<Eigen::Index>(0, -o); i < na && i + o < nb; ++i) sum += m(i, i + o), ++count;
    if (count >= need && sum / count < best) best = sum / count, best_o = o;
  }
  return double(best_o);
}

}  // namespace

Status write_motion_map_figure(const Clip& a, const Clip* b, const std::string& png_path, std::string* description,
                               const GaitLoopOptions& gait) {
  if (auto e = too_long_for_a_map(a, "")) return *e;
  if (b)
    if (auto e = too_long_for_a_map(*b, "")) return *e;
  const Eigen::MatrixXd map = motion_map(a, b ? *b : a);
  MotionMapLines lines;
  char text[256];
  if (!b) {
    auto loop = make_gait_loop(a, gait);
    if (loop) lines.period_frames = loop->period_frames;
    if (loop)
      std::snprintf(text, sizeof text, "%dx%d frames, period %.2f frames (%.3f s)", int(map.rows()), int(map.cols()),
                    loop->period_frames, loop->period_s);
    else
      std::snprintf(text, sizeof text, "%dx%d frames, no period found (%s)", int(map.rows()), int(map.cols()),
                    loop.error().message.c_str());
  } else {
    lines.blend_offset_frames = best_blend_offset(map);
    std::snprintf(text, sizeof text, "%dx%d frames, best blending line at offset %+.0f frames", int(map.rows()),
                  int(map.cols()), *lines.blend_offset_frames);
  }
  if (description) *description = text;
  return write_motion_map_png(map, png_path, lines);
}

}  // namespace plm
