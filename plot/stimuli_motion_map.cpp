#include "plot/stimuli_motion_map.h"

#include <cstdio>
#include <filesystem>

namespace plm::plot {

MotionMapWriter motion_map_writer(MapScale scale, double shared_max_m) {
  return [scale, shared_max_m](const Eigen::MatrixXd& map, const std::string& path, const MotionMapLines& lines) -> Status {
    std::filesystem::path stem(path);
    const std::string ext = stem.extension().string();
    if (ext == ".png" || ext == ".svg" || ext == ".pdf") stem.replace_extension();
    MotionMap m;
    m.title = "Motion map: distance of every frame pair";
    m.rows = static_cast<int>(map.rows()), m.cols = static_cast<int>(map.cols());
    for (Eigen::Index i = 0; i < map.rows(); ++i)
      for (Eigen::Index j = 0; j < map.cols(); ++j) m.values.push_back(map(i, j));
    m.row_label = lines.blend_offset_frames ? "first clip" : "clip";
    m.col_label = lines.blend_offset_frames ? "second clip" : "clip (again)";
    m.value_label = "mean joint distance";
    m.value_unit = "m";
    if (scale == MapScale::shared) m.lo = 0, m.hi = shared_max_m;
    char text[96];
    if (lines.period_frames) {
      std::snprintf(text, sizeof text, "detected period (%.1f frames)", *lines.period_frames);
      m.diagonals = {*lines.period_frames, -*lines.period_frames};
      m.diagonal_legend = text;
    }
    if (lines.blend_offset_frames) {
      std::snprintf(text, sizeof text, "best blending line (%+.0f frames)", *lines.blend_offset_frames);
      m.best = {*lines.blend_offset_frames};
      m.best_legend = text;
    }
    auto f = write_figure(motion_map_chart(m), stem.string());
    if (!f) return f.error();
    return Ok{};
  };
}

}  // namespace plm::plot
