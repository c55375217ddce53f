#pragma once
// What the metric compares, per walker: the loop resampled to N samples per
// cycle, with parent-relative rotations, display-frame positions (FK of the
// mannequin) and velocities (periodic central differences at the clip's own
// frame rate, taken before resampling).
#include <vector>

#include "metric/metric.h"

namespace plm {

// Velocities of every frame of a loop, #F by #J, m/s: (p[f+1] − p[f−1]) · rate / 2
// with indices wrapping (the frame after the last is frame 0).
std::vector<std::vector<Vec3>> loop_velocities(const Clip& loop);

// Features of one walker resampled to `samples` per cycle (sample s at time
// s·duration/N; rotations slerped, positions by FK of the sampled pose,
// velocities interpolated linearly between the native frames' velocities).
WalkerFeatures compute_features(const Walker& walker, int samples);

// Features of one native frame (index wraps), as a 1-sample WalkerFeatures.
WalkerFeatures frame_features(const Walker& walker, int frame);

}  // namespace plm
