#pragma once
// A motion clip: a skeleton and a sequence of poses at a fixed frame rate.
#include <vector>

#include "stimuli/skeleton.h"

namespace plm {

struct Clip {
  Skeleton skeleton;
  double frame_rate = 0.0;   // frames per second
  std::vector<Pose> frames;  // #F poses, each with #J rotations

  int frame_count() const { return static_cast<int>(frames.size()); }
  double duration() const { return frame_rate > 0 ? frame_count() / frame_rate : 0.0; }
};

// Pose of a looping clip at time t (seconds, any real value): the loop wraps
// from its last frame back to its first, rotations slerped, translation lerped.
Pose sample_loop(const Clip& loop, double t);

}  // namespace plm
