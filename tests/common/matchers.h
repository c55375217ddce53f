#pragma once
// Matchers that make the math tests read well.
#include <gtest/gtest.h>

#include "stimuli/quaternion.h"

// Same rotation (q and -q are equal) within `tol` radians.
#define EXPECT_QUATERNION_EQ(a, b, tol) EXPECT_LE(plm::angle_between((a), (b)), (tol)) \
  << "rotations differ: " << (a).coeffs().transpose() << " vs " << (b).coeffs().transpose()

#define EXPECT_VEC3_NEAR(a, b, tol) EXPECT_LE(((a) - (b)).norm(), (tol)) \
  << "vectors differ: " << (a).transpose() << " vs " << (b).transpose()
