#include "stimuli/quaternion.h"

#include <cmath>

#include "matchers.h"

namespace plm {

TEST(Quaternion, AngleOfQAndMinusQIsZero) {
  const Quat q = axis_angle(Vec3(1, 2, 3), 0.7);
  Quat minus_q = q;
  minus_q.coeffs() *= -1.0;
  EXPECT_NEAR(angle_between(q, minus_q), 0.0, 1e-7);
}

TEST(Quaternion, AngleOfTwoPiMinusOneRotationIsOne) {
  // A rotation by 2π−1 about an axis is a rotation by 1 the other way; w < 0
  // here, the case glm::angle gets wrong.
  const Quat q = axis_angle(Vec3(0, 1, 0), 2 * M_PI - 1.0);
  ASSERT_LT(q.w(), 0.0);
  EXPECT_NEAR(rotation_angle(q), 1.0, 1e-12);
  EXPECT_NEAR(angle_between(q, Quat::Identity()), 1.0, 1e-12);
}

TEST(Quaternion, AngleBetweenTwoRotationsAboutOneAxis) {
  EXPECT_NEAR(angle_between(axis_angle(Vec3::UnitX(), 0.3), axis_angle(Vec3::UnitX(), 1.1)), 0.8, 1e-12);
}

TEST(Quaternion, SlerpHalfway) {
  const Quat a = Quat::Identity();
  const Quat b = axis_angle(Vec3::UnitZ(), 1.0);
  EXPECT_QUATERNION_EQ(slerp_shortest(a, b, 0.5), axis_angle(Vec3::UnitZ(), 0.5), 1e-9);
}

TEST(Quaternion, HemisphereContinuityFlipsSigns) {
  std::vector<Quat> track = {axis_angle(Vec3::UnitY(), 0.1), axis_angle(Vec3::UnitY(), 0.2)};
  track[1].coeffs() *= -1.0;
  make_hemisphere_continuous(track);
  EXPECT_GT(track[0].coeffs().dot(track[1].coeffs()), 0.0);
  EXPECT_QUATERNION_EQ(track[1], axis_angle(Vec3::UnitY(), 0.2), 1e-12);
}

TEST(Quaternion, HeadingOfYaw) {
  EXPECT_NEAR(heading_of(axis_angle(Vec3::UnitY(), 0.4)), 0.4, 1e-12);
}

}  // namespace plm
