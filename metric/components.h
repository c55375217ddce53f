#pragma once
// The paper's distance components (eq. 1–3) per joint, and their weighted sum
// over the weight groups (left and right share one weight).
#include "metric/metric.h"

namespace plm {

// Per-joint difference of sample i of a and sample j of b, written to x (#J):
// angles θ = rotation angle of q⁻¹q' (angle_between, exact near 0) radians; positions ‖p − p'‖ metres;
// velocities ‖v − v'‖ m/s.
void joint_differences(Component component, const WalkerFeatures& a, int i, const WalkerFeatures& b, int j,
                       double* x);

// Σ_g w_g Σ_{k∈g} F(x_k) of one term; x holds #J per-joint differences.
double term_distance(const MetricTerm& term, const WeightGroups& groups, const double* x);

// The term's weight on each of `joints` joints: the sum of the weights of the
// groups holding the joint (0 for a joint in no group; a group without a
// weight counts 0), so that term_distance = Σ_k weight_k F(x_k). Joint
// indices outside [0, joints) are ignored.
std::vector<double> joint_weights(const MetricTerm& term, const WeightGroups& groups, int joints);

}  // namespace plm
