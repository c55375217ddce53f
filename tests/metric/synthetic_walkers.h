#pragma once
// Synthetic walkers for tests and benchmarks: sinusoidal joint rotations on the
// mannequin, with per-walker amplitudes, phases and pelvis bob.
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "stimuli/mannequin.h"
#include "stimuli/stimulus_set.h"

namespace plm::testing {

// Walker i of a deterministic family: every joint swings about X (and a little
// about Z) with amplitudes drawn from `seed`; one loop of `frames` at `rate` Hz.
inline Walker synthetic_walker(int i, uint64_t seed = 7, int frames = 72, double rate = 60.0) {
  std::mt19937_64 rng(seed * 1000003ull + i);
  std::uniform_real_distribution<double> amp(0.05, 0.6), ph(0.0, 6.283185307179586), bob(0.005, 0.04);
  const Skeleton& s = mannequin_skeleton();
  const int J = s.joint_count();
  std::vector<double> ax(J), az(J), px(J), pz(J);
  for (int j = 0; j < J; ++j) ax[j] = amp(rng), az[j] = 0.3 * amp(rng), px[j] = ph(rng), pz[j] = ph(rng);
  const double b = bob(rng);
  Walker w;
  w.id = "S" + std::to_string(i + 1);
  w.label = i % 3 == 0 ? "female" : "male";
  w.loop.skeleton = s;
  w.loop.frame_rate = rate;
  w.period = frames / rate;
  for (int f = 0; f < frames; ++f) {
    const double t = 6.283185307179586 * f / frames;
    Pose p;
    p.root_translation = Vec3(0, b * std::sin(2 * t), 0);
    for (int j = 0; j < J; ++j) {
      const Quat q = Quat(Eigen::AngleAxisd(ax[j] * std::sin(t + px[j]), Vec3::UnitX())) *
                     Quat(Eigen::AngleAxisd(az[j] * std::sin(t + pz[j]), Vec3::UnitZ()));
      p.local_rotations.push_back(q.normalized());
    }
    w.loop.frames.push_back(p);
  }
  return w;
}

inline StimulusSet synthetic_set(int count, uint64_t seed = 7) {
  StimulusSet set;
  set.name = "synthetic";
  for (int i = 0; i < count; ++i) set.walkers.push_back(synthetic_walker(i, seed));
  set.hash = compute_stimulus_set_hash(set);
  return set;
}

}  // namespace plm::testing
