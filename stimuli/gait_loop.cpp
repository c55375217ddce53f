#include "stimuli/gait_loop.h"

namespace plm {

Result<GaitLoop> make_gait_loop(const Clip&, const GaitLoopOptions&) {
  return InputError{"", "", "gait loops are not implemented yet"};
}

Clip to_walk_in_place(const Clip& loop) { return loop; }

double seam_error(const Clip&) { return 0.0; }

}  // namespace plm
