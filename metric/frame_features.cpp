#include "metric/frame_features.h"

#include <algorithm>
#include <cmath>

#include "metric/metric.h"
#include "stimuli/clip.h"
#include "stimuli/forward_kinematics.h"
#include "stimuli/stimulus_set.h"

namespace plm {

FrameFeatures::FrameFeatures(int frames, int joints)
    : frames_(std::max(0, frames)),
      joints_(std::max(0, joints)),
      stride_((std::max(0, joints) + kLanes - 1) / kLanes * kLanes) {
  const size_t rows = static_cast<size_t>(frames_) * stride_;
  positions_.assign(3 * rows, 0.0f);
  velocities_.assign(3 * rows, 0.0f);
  rotations_.assign(4 * rows, 0.0f);
  // The identity (w = 1) on every joint, padding included: padding lanes then
  // give angle 0 and never a 0/0.
  for (int f = 0; f < frames_; ++f) std::fill_n(rotations_.data() + static_cast<size_t>(f) * 4 * stride_, stride_, 1.0f);
}

void FrameFeatures::set_rotation(int frame, int joint, double w, double x, double y, double z) {
  // Normalised in double: the angle kernel relies on unit quaternions.
  const double n = std::sqrt(w * w + x * x + y * y + z * z);
  if (n > 0) w /= n, x /= n, y /= n, z /= n;
  float* r = rotations_.data() + static_cast<size_t>(frame) * 4 * stride_ + joint;
  r[0] = static_cast<float>(w), r[stride_] = static_cast<float>(x);
  r[2 * stride_] = static_cast<float>(y), r[3 * stride_] = static_cast<float>(z);
}

void FrameFeatures::set_position(int frame, int joint, double x, double y, double z) {
  float* p = positions_.data() + static_cast<size_t>(frame) * 3 * stride_ + joint;
  p[0] = static_cast<float>(x), p[stride_] = static_cast<float>(y), p[2 * stride_] = static_cast<float>(z);
}

void FrameFeatures::set_velocity(int frame, int joint, double x, double y, double z) {
  float* v = velocities_.data() + static_cast<size_t>(frame) * 3 * stride_ + joint;
  v[0] = static_cast<float>(x), v[stride_] = static_cast<float>(y), v[2 * stride_] = static_cast<float>(z);
}

bool FrameFeatures::append(const FrameFeatures& other) {
  if (frames_ == 0 && joints_ == 0) {
    *this = other;
    return true;
  }
  if (other.joints_ != joints_) return false;
  positions_.insert(positions_.end(), other.positions_.begin(), other.positions_.end());
  velocities_.insert(velocities_.end(), other.velocities_.begin(), other.velocities_.end());
  rotations_.insert(rotations_.end(), other.rotations_.begin(), other.rotations_.end());
  frames_ += other.frames_;
  return true;
}

FrameFeatures FrameFeatures::subset(const std::vector<int>& frames) const {
  FrameFeatures out(static_cast<int>(frames.size()), joints_);
  const size_t s = stride_;
  for (size_t i = 0; i < frames.size(); ++i) {
    const size_t f = frames[i];
    std::copy_n(positions_.data() + f * 3 * s, 3 * s, out.positions_.data() + i * 3 * s);
    std::copy_n(velocities_.data() + f * 3 * s, 3 * s, out.velocities_.data() + i * 3 * s);
    std::copy_n(rotations_.data() + f * 4 * s, 4 * s, out.rotations_.data() + i * 4 * s);
  }
  return out;
}

FrameFeatures FrameFeatures::joint_subset(const std::vector<int>& joints) const {
  FrameFeatures out(frames_, static_cast<int>(joints.size()));
  const size_t s = stride_, t = out.stride_;
  for (size_t f = 0; f < static_cast<size_t>(frames_); ++f)
    for (size_t i = 0; i < joints.size(); ++i) {
      const size_t k = joints[i];
      for (size_t c = 0; c < 3; ++c) {
        out.positions_[(f * 3 + c) * t + i] = positions_[(f * 3 + c) * s + k];
        out.velocities_[(f * 3 + c) * t + i] = velocities_[(f * 3 + c) * s + k];
      }
      for (size_t c = 0; c < 4; ++c) out.rotations_[(f * 4 + c) * t + i] = rotations_[(f * 4 + c) * s + k];
    }
  return out;
}

FrameFeatures pack_features(const WalkerFeatures& features) {
  const int n = features.samples;
  const int J = n > 0 && !features.rotations.empty() ? static_cast<int>(features.rotations[0].size()) : 0;
  FrameFeatures out(n > 0 ? n : 0, J);
  for (int s = 0; s < n; ++s)
    for (int k = 0; k < J; ++k) {
      const Quat& q = features.rotations[s][k];
      out.set_rotation(s, k, q.w(), q.x(), q.y(), q.z());
      const Vec3& p = features.positions[s][k];
      out.set_position(s, k, p.x(), p.y(), p.z());
      const Vec3& v = features.velocities[s][k];
      out.set_velocity(s, k, v.x(), v.y(), v.z());
    }
  return out;
}

FrameFeatures pack_clip(const Clip& clip, bool looping) {
  const int F = clip.frame_count();
  const int J = clip.skeleton.joint_count();
  FrameFeatures out(F, J);
  if (F == 0) return out;
  const std::vector<std::vector<Vec3>> p = global_positions(clip);
  for (int f = 0; f < F; ++f) {
    // Central differences over two frame intervals (the loop wraps); an open
    // clip's first and last frames take the one-sided difference instead.
    int prev = f - 1, next = f + 1;
    double span = 2.0;
    if (looping) {
      prev = (f + F - 1) % F, next = (f + 1) % F;
    } else {
      if (prev < 0) prev = 0, span = 1.0;
      if (next >= F) next = F - 1, span = 1.0;
      if (F == 1) span = 1.0;  // a single frame: velocity 0
    }
    for (int k = 0; k < J; ++k) {
      const Quat& q = clip.frames[f].local_rotations[k];
      out.set_rotation(f, k, q.w(), q.x(), q.y(), q.z());
      out.set_position(f, k, p[f][k].x(), p[f][k].y(), p[f][k].z());
      const Vec3 v = (p[next][k] - p[prev][k]) * (clip.frame_rate / span);
      out.set_velocity(f, k, v.x(), v.y(), v.z());
    }
  }
  return out;
}

FrameFeatures pack_frames(const Walker& walker) { return pack_clip(walker.loop, true); }

}  // namespace plm
