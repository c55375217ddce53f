#pragma once
// Frames packed for the runtime metric's float kernels (docs/metric-runtime.md):
// per frame, the joints' rotations, positions and velocities as float
// structure-of-arrays rows, the joints padded to a multiple of kLanes so every
// kernel runs on whole SIMD chunks. Padding joints hold the identity rotation
// and zero position and velocity; the metric gives them weight 0.
//
// This header is part of the runtime: no JSON, no import, baking or fitting.
#include <cstddef>
#include <vector>

namespace plm {

struct Clip;
struct Walker;
struct WalkerFeatures;

class FrameFeatures {
 public:
  static constexpr int kLanes = 8;  // joints are padded to a multiple of this

  FrameFeatures() = default;
  // `frames` frames of `joints` joints (both >= 0): rotations identity,
  // positions and velocities zero.
  FrameFeatures(int frames, int joints);

  int frames() const { return frames_; }
  int joints() const { return joints_; }
  int stride() const { return stride_; }  // joints rounded up to a multiple of kLanes
  bool empty() const { return frames_ == 0; }

  // Setters; values are rounded to float. Rotations are quaternions (w, x,
  // y, z), parent-relative, normalised here; positions metres, velocities m/s, in the
  // frame the metric compares (for walkers: the display frame).
  void set_rotation(int frame, int joint, double w, double x, double y, double z);
  void set_position(int frame, int joint, double x, double y, double z);
  void set_velocity(int frame, int joint, double x, double y, double z);

  // Packed rows of one frame. positions(f) and velocities(f): 3·stride()
  // floats, x of every joint, then y, then z (joint k at [k], [stride()+k],
  // [2·stride()+k]); rotations(f): 4·stride() floats, w, x, y, z rows.
  const float* positions(int frame) const { return positions_.data() + static_cast<size_t>(frame) * 3 * stride_; }
  const float* velocities(int frame) const { return velocities_.data() + static_cast<size_t>(frame) * 3 * stride_; }
  const float* rotations(int frame) const { return rotations_.data() + static_cast<size_t>(frame) * 4 * stride_; }

  // Appends the frames of `other`; false (and nothing appended) when its
  // joint count differs. A block of 0 frames and 0 joints takes the other's shape.
  bool append(const FrameFeatures& other);
  // The given frames (indices into this block, in range), in that order.
  FrameFeatures subset(const std::vector<int>& frames) const;
  // Every frame with only the given joints (indices in range), in that order.
  FrameFeatures joint_subset(const std::vector<int>& joints) const;

 private:
  int frames_ = 0, joints_ = 0, stride_ = 0;
  std::vector<float> positions_, velocities_, rotations_;
};

// One frame per sample of resampled features (Metric::prepare): the samples
// Metric::clip_distance compares.
FrameFeatures pack_features(const WalkerFeatures& features);

// Every native frame of a clip: parent-relative rotations, joint positions by
// forward kinematics in the clip's frame, and velocities by central
// differences at the clip's frame rate. `looping`: the frame after the last
// is frame 0 (a gait loop; for a walker's loop these are exactly the frames
// Metric::frame_distance compares); otherwise the end frames use one-sided
// differences.
FrameFeatures pack_clip(const Clip& clip, bool looping = true);

// pack_clip of the walker's loop.
FrameFeatures pack_frames(const Walker& walker);

}  // namespace plm
