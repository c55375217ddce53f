#include "metric/components.h"

#include "metric/shaping.h"

namespace plm {

void joint_differences(Component component, const WalkerFeatures& a, int i, const WalkerFeatures& b, int j,
                       double* x) {
  switch (component) {
    case Component::angles: {
      const auto& qa = a.rotations[i];
      const auto& qb = b.rotations[j];
      for (size_t k = 0; k < qa.size(); ++k) x[k] = angle_between(qa[k], qb[k]);
      break;
    }
    case Component::positions: {
      const auto& pa = a.positions[i];
      const auto& pb = b.positions[j];
      for (size_t k = 0; k < pa.size(); ++k) x[k] = (pa[k] - pb[k]).norm();
      break;
    }
    case Component::velocities: {
      const auto& va = a.velocities[i];
      const auto& vb = b.velocities[j];
      for (size_t k = 0; k < va.size(); ++k) x[k] = (va[k] - vb[k]).norm();
      break;
    }
  }
}

double term_distance(const MetricTerm& term, const WeightGroups& groups, const double* x) {
  double d = 0.0;
  for (int g = 0; g < groups.group_count(); ++g) {
    const double w = g < static_cast<int>(term.group_weights.size()) ? term.group_weights[g] : 0.0;
    if (w == 0.0) continue;
    double s = 0.0;
    for (int k : groups.joints[g]) s += shape(term.shaping, x[k], term.n, term.scale);
    d += w * s;
  }
  return d;
}

std::vector<double> joint_weights(const MetricTerm& term, const WeightGroups& groups, int joints) {
  std::vector<double> w(joints > 0 ? joints : 0, 0.0);
  for (int g = 0; g < groups.group_count(); ++g) {
    const double wg = g < static_cast<int>(term.group_weights.size()) ? term.group_weights[g] : 0.0;
    for (int k : groups.joints[g])
      if (k >= 0 && k < joints) w[k] += wg;
  }
  return w;
}

}  // namespace plm
