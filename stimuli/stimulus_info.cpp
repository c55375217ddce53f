#include "stimuli/stimulus_info.h"

#include <cstdio>
#include <filesystem>
#include <limits>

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
  std::snprintf(line, sizeof line, "%-10s %-10s %9s %7s %6s %11s\n", "id", "label", "period_s", "frames", "fps",
                "seam_error");
  out += line;
  for (const Walker& w : set.walkers) {
    std::snprintf(line, sizeof line, "%-10s %-10s %9.3f %7d %6g %11.2f\n", w.id.c_str(),
                  w.label.empty() ? "-" : w.label.c_str(), w.period, w.loop.frame_count(), w.loop.frame_rate,
                  w.seam_error);
    out += line;
  }
  return out;
}

Result<Clip> motion_map_clip(const std::string& what, const StimulusSet* set) {
  if (std::filesystem::is_regular_file(what)) return import_walk_on_mannequin(what, BvhImportOptions{});
  if (!set) return InputError{what, "", "no such BVH file (or give --stimuli SET to name a walker)"};
  const Walker* w = set->find(what);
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

Status write_motion_map_figure(const Clip& a, const Clip* b, const std::string& png_path, std::string* description) {
  const Eigen::MatrixXd map = motion_map(a, b ? *b : a);
  MotionMapLines lines;
  char text[256];
  if (!b) {
    auto loop = make_gait_loop(a);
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
