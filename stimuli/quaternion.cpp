#include "stimuli/quaternion.h"

#include <algorithm>
#include <cmath>

namespace plm {

double angle_between(const Quat& a, const Quat& b) {
  // The rotation angle of a⁻¹b from its vector and scalar parts: atan2 is exact
  // near 0, where matched poses are (acos of a dot product near 1 loses half the
  // digits: 1e-8 rad would read as 0 or 2e-8). |w| takes the shorter way round.
  const Quat r = a.conjugate() * b;
  return 2.0 * std::atan2(r.vec().norm(), std::abs(r.w()));
}

double rotation_angle(const Quat& q) { return angle_between(q, Quat::Identity()); }

Quat slerp_shortest(const Quat& a, const Quat& b, double t) {
  // Eigen's slerp already takes the shorter arc; normalise against drift.
  return a.slerp(t, b).normalized();
}

void make_hemisphere_continuous(std::vector<Quat>& track) {
  for (size_t i = 1; i < track.size(); ++i)
    if (track[i - 1].coeffs().dot(track[i].coeffs()) < 0.0) track[i].coeffs() *= -1.0;
}

Quat axis_angle(const Vec3& axis, double radians) {
  return Quat(Eigen::AngleAxisd(radians, axis.normalized()));
}

Quat rotation_between(const Vec3& from, const Vec3& to) {
  return Quat::FromTwoVectors(from, to).normalized();
}

double heading_of(const Quat& q) {
  const Vec3 f = q * Vec3::UnitZ();
  return std::atan2(f.x(), f.z());
}

}  // namespace plm
