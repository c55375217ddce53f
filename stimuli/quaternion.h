#pragma once
// Quaternion helpers on Eigen::Quaterniond. Reminder: the constructor is
// (w, x, y, z) but coeffs() is (x, y, z, w).
#include <Eigen/Geometry>
#include <vector>

namespace plm {

using Vec3 = Eigen::Vector3d;
using Quat = Eigen::Quaterniond;

// Angle between two rotations: the rotation angle of a⁻¹b, radians in [0, π],
// as 2·atan2(|vec(a⁻¹b)|, |w(a⁻¹b)|), exact near 0 (docs/definitions in
// docs/plm-fit.md). q and −q are the same rotation, hence the absolute value.
double angle_between(const Quat& a, const Quat& b);

// Rotation angle of q itself, in [0, π].
double rotation_angle(const Quat& q);

// Shortest-path spherical interpolation, t in [0, 1].
Quat slerp_shortest(const Quat& a, const Quat& b, double t);

// Flips signs along a sequence so consecutive quaternions lie in the same
// hemisphere (dot ≥ 0); needed before averaging or blending a track.
void make_hemisphere_continuous(std::vector<Quat>& track);

// Rotation about a unit axis by an angle in radians.
Quat axis_angle(const Vec3& axis, double radians);

// Rotation taking unit direction `from` onto unit direction `to` (minimal arc).
Quat rotation_between(const Vec3& from, const Vec3& to);

// Heading (yaw about +Y) of a rotation: angle of its rotated +Z in the XZ plane.
double heading_of(const Quat& q);

}  // namespace plm
