#include "stimuli/skeleton.h"

#include <set>

namespace plm {

std::optional<int> Skeleton::find(const std::string& name) const {
  for (int j = 0; j < joint_count(); ++j)
    if (names[j] == name) return j;
  return std::nullopt;
}

std::vector<int> Skeleton::children(int joint) const {
  std::vector<int> out;
  for (int j = 0; j < joint_count(); ++j)
    if (parents[j] == joint) out.push_back(j);
  return out;
}

std::string Skeleton::validate() const {
  const size_t n = names.size();
  if (n == 0) return "skeleton has no joints";
  if (parents.size() != n || offsets.size() != n || end_offsets.size() != n)
    return "skeleton arrays differ in size";
  if (parents[0] != -1) return "joint 0 must be the root";
  std::set<std::string> seen;
  for (size_t j = 0; j < n; ++j) {
    if (j > 0 && (parents[j] < 0 || parents[j] >= static_cast<int>(j)))
      return "joint '" + names[j] + "' has an invalid parent";
    if (!seen.insert(names[j]).second) return "duplicate joint name '" + names[j] + "'";
  }
  return "";
}

}  // namespace plm
