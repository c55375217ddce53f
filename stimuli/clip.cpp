#include "stimuli/clip.h"

#include <cmath>

namespace plm {

Pose sample_loop(const Clip& loop, double t) {
  const int n = loop.frame_count();
  const double f = t * loop.frame_rate;
  // Wrap into [0, n): a loop's frame n is its frame 0.
  double wrapped = std::fmod(f, static_cast<double>(n));
  if (wrapped < 0) wrapped += n;
  const int i0 = static_cast<int>(wrapped) % n;
  const int i1 = (i0 + 1) % n;
  const double a = wrapped - std::floor(wrapped);
  const Pose& p0 = loop.frames[i0];
  const Pose& p1 = loop.frames[i1];
  Pose out;
  out.root_translation = (1 - a) * p0.root_translation + a * p1.root_translation;
  out.local_rotations.resize(p0.local_rotations.size());
  for (size_t j = 0; j < p0.local_rotations.size(); ++j)
    out.local_rotations[j] = slerp_shortest(p0.local_rotations[j], p1.local_rotations[j], a);
  return out;
}

}  // namespace plm
