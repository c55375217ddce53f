// component_map (the figures' motion maps) against the double sum of
// joint_differences it replaced with the runtime's float kernels.
#include "metric/motion_maps.h"

#include <gtest/gtest.h>

#include "metric/components.h"
#include "runtime_fixtures.h"

namespace {

TEST(ComponentMap, IsTheSummedPerJointDifferences) {
  const auto walkers = plm::testing::procedural_walkers(2);
  const plm::WalkerFeatures a = plm::compute_features(walkers[0], 40), b = plm::compute_features(walkers[1], 50);
  const std::vector<int> forearms = {plm::mannequin_joint::forearm_l, plm::mannequin_joint::forearm_r};
  const std::vector<int> twice = {plm::mannequin_joint::thigh_l, plm::mannequin_joint::thigh_l};
  std::vector<int> all(21);
  for (int k = 0; k < 21; ++k) all[k] = k;
  std::vector<double> x(21);
  for (plm::Component c : {plm::Component::angles, plm::Component::positions, plm::Component::velocities})
    for (const std::vector<int>* joints : {&forearms, &twice, static_cast<const std::vector<int>*>(&all)}) {
      const Eigen::MatrixXd M = plm::component_map(a, b, c, *joints);
      ASSERT_EQ(M.rows(), 40);
      ASSERT_EQ(M.cols(), 50);
      for (int i = 0; i < 40; ++i)
        for (int j = 0; j < 50; ++j) {
          plm::joint_differences(c, a, i, b, j, x.data());
          double ref = 0;
          for (int k : *joints) ref += x[k];
          // Float: 1e-5 relative, and the inputs' rounding (about 1e-7 of
          // magnitudes up to a few m or m/s) per joint.
          EXPECT_NEAR(M(i, j), ref, 1e-5 * ref + 1e-6 * joints->size()) << to_string(c) << " " << i << " " << j;
        }
    }
}

TEST(ComponentMap, EmptyFeaturesGiveAnEmptyMap) {
  const plm::WalkerFeatures empty, one = plm::testing::random_features(3, 21, 1);
  EXPECT_EQ(plm::component_map(empty, one, plm::Component::positions, {0}).size(), 0);
  EXPECT_EQ(plm::component_map(one, empty, plm::Component::positions, {0}).cols(), 0);
}

}  // namespace
