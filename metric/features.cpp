#include "metric/features.h"

#include <cmath>

#include "stimuli/forward_kinematics.h"

namespace plm {

std::vector<std::vector<Vec3>> loop_velocities(const Clip& loop) {
  const std::vector<std::vector<Vec3>> p = global_positions(loop);
  const int f = static_cast<int>(p.size());
  std::vector<std::vector<Vec3>> v(f);
  for (int i = 0; i < f; ++i) {
    const auto& prev = p[(i + f - 1) % f];
    const auto& next = p[(i + 1) % f];
    v[i].resize(next.size());
    // Central difference over two frame intervals; periodic because the loop wraps.
    for (size_t j = 0; j < next.size(); ++j) v[i][j] = (next[j] - prev[j]) * (loop.frame_rate / 2.0);
  }
  return v;
}

WalkerFeatures compute_features(const Walker& walker, int samples) {
  const Clip& loop = walker.loop;
  WalkerFeatures out;
  out.samples = samples;
  const int f = loop.frame_count();
  if (f == 0 || samples <= 0 || loop.frame_rate <= 0) return out;
  const auto vel = loop_velocities(loop);
  const double duration = f / loop.frame_rate;
  out.rotations.resize(samples);
  out.positions.resize(samples);
  out.velocities.resize(samples);
  for (int s = 0; s < samples; ++s) {
    const double t = s * duration / samples;
    const Pose pose = sample_loop(loop, t);
    GlobalPose g = forward_kinematics(loop.skeleton, pose);
    out.rotations[s] = pose.local_rotations;
    out.positions[s] = std::move(g.positions);
    // Velocities were taken at the native rate; interpolate them to the sample time.
    const double fr = t * loop.frame_rate;
    const int i0 = static_cast<int>(std::floor(fr)) % f;
    const int i1 = (i0 + 1) % f;
    const double a = fr - std::floor(fr);
    out.velocities[s].resize(vel[i0].size());
    for (size_t j = 0; j < vel[i0].size(); ++j) out.velocities[s][j] = (1 - a) * vel[i0][j] + a * vel[i1][j];
  }
  return out;
}

WalkerFeatures frame_features(const Walker& walker, int frame) {
  const Clip& loop = walker.loop;
  WalkerFeatures out;
  const int f = loop.frame_count();
  if (f == 0) return out;
  const int i = ((frame % f) + f) % f;
  const Pose& pose = loop.frames[i];
  const Pose& prev = loop.frames[(i + f - 1) % f];
  const Pose& next = loop.frames[(i + 1) % f];
  const auto pp = forward_kinematics(loop.skeleton, prev).positions;
  const auto pn = forward_kinematics(loop.skeleton, next).positions;
  out.samples = 1;
  out.rotations = {pose.local_rotations};
  out.positions = {forward_kinematics(loop.skeleton, pose).positions};
  out.velocities.resize(1);
  for (size_t j = 0; j < pn.size(); ++j) out.velocities[0].push_back((pn[j] - pp[j]) * (loop.frame_rate / 2.0));
  return out;
}

}  // namespace plm
