#pragma once
// The figure writer plm-stimuli installs for its motion maps
// (stimuli/motion_map.h keeps the runtime library free of drawing code).
#include "plot/motion_map_figure.h"
#include "stimuli/motion_map.h"

namespace plm::plot {

// A writer that draws the map (metres) with frame axes, a colour bar and its
// lines, and writes <stem>.svg, .pdf and .png, where <stem> is the path without
// a .png/.svg/.pdf extension. `shared`: the colour bar spans 0 to `shared_max_m`
// metres for every map, so maps drawn apart can be compared; `own`: 0 to the map's maximum.
MotionMapWriter motion_map_writer(MapScale scale, double shared_max_m);

}  // namespace plm::plot
