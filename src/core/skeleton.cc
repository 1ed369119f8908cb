#include "mib/core/skeleton.h"

#include <string>
#include <unordered_set>

namespace mib {

Skeleton::Skeleton(std::vector<Joint> joints) : joints_(std::move(joints)) {}

int Skeleton::find(std::string_view name) const {
  for (int i = 0; i < num_joints(); ++i) {
    if (joints_[i].name == name) return i;
  }
  return -1;
}

int Skeleton::chain_end(int index) const {
  for (std::vector<int> next = children(index); next.size() == 1; next = children(index)) {
    index = next.front();
  }
  return index;
}

std::vector<int> Skeleton::children(int index) const {
  std::vector<int> result;
  for (int i = index + 1; i < num_joints(); ++i) {
    if (joints_[i].parent == index) result.push_back(i);
  }
  return result;
}

bool Skeleton::has_translation_channels(int index) const {
  for (const Channel c : joints_[index].channels) {
    if (c == Channel::kXposition || c == Channel::kYposition || c == Channel::kZposition) {
      return true;
    }
  }
  return false;
}

std::string Skeleton::validate() const {
  if (joints_.empty()) return "the skeleton has no joints";
  std::unordered_set<std::string> names;
  for (int i = 0; i < num_joints(); ++i) {
    const Joint& joint = joints_[i];
    const std::string label = "joint " + std::to_string(i) + " (\"" + joint.name + "\")";
    if (joint.name.empty()) return "joint " + std::to_string(i) + " has an empty name";
    if (!names.insert(joint.name).second) return label + ": duplicate name";
    if (i == 0 && joint.parent != -1) return label + ": the first joint must be the root";
    if (i > 0 && (joint.parent < 0 || joint.parent >= i)) {
      return label + ": parent index " + std::to_string(joint.parent) +
             " must refer to an earlier joint";
    }
    if (!joint.offset.allFinite()) return label + ": offset is not finite";
    if (joint.end_site && !joint.end_site->allFinite()) return label + ": end site is not finite";
  }
  return {};
}

bool skeletons_equal(const Skeleton& a, const Skeleton& b, double tolerance) {
  if (a.num_joints() != b.num_joints()) return false;
  for (int i = 0; i < a.num_joints(); ++i) {
    const Joint& ja = a.joint(i);
    const Joint& jb = b.joint(i);
    if (ja.name != jb.name || ja.parent != jb.parent) return false;
    if ((ja.offset - jb.offset).cwiseAbs().maxCoeff() > tolerance) return false;
    if (ja.end_site.has_value() != jb.end_site.has_value()) return false;
    if (ja.end_site && (*ja.end_site - *jb.end_site).cwiseAbs().maxCoeff() > tolerance) {
      return false;
    }
  }
  return true;
}

}  // namespace mib
