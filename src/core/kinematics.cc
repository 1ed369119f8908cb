#include "mib/core/kinematics.h"

namespace mib {

namespace {

// `parent_of(i)`: joint i's parent, -1 for the root.
template <typename ParentOf>
void forward_kinematics_by(int n, ParentOf parent_of, const Pose& pose, GlobalPose* out) {
  out->rotations.resize(n);
  out->positions.resize(n);
  for (int i = 0; i < n; ++i) {
    const int parent = parent_of(i);
    if (parent < 0) {
      out->rotations[i] = pose.rotations[i];
      out->positions[i] = pose.translations[i];
    } else {
      // Parents precede children, so the parent's global transform is already final.
      out->rotations[i] = out->rotations[parent] * pose.rotations[i];
      out->positions[i] = out->rotations[parent] * pose.translations[i] + out->positions[parent];
    }
  }
}

}  // namespace

void forward_kinematics(const Skeleton& skeleton, const Pose& pose, GlobalPose* out) {
  forward_kinematics_by(
      skeleton.num_joints(), [&](int i) { return skeleton.joint(i).parent; }, pose, out);
}

void forward_kinematics(std::span<const int> parents, const Pose& pose, GlobalPose* out) {
  forward_kinematics_by(
      static_cast<int>(parents.size()), [&](int i) { return parents[static_cast<size_t>(i)]; },
      pose, out);
}

GlobalPose forward_kinematics(const Skeleton& skeleton, const Pose& pose) {
  GlobalPose global;
  forward_kinematics(skeleton, pose, &global);
  return global;
}

void inverse_kinematics_local(const Skeleton& skeleton, const GlobalPose& global, Pose* out) {
  const int n = skeleton.num_joints();
  out->rotations.resize(n);
  out->translations.resize(n);
  for (int i = 0; i < n; ++i) {
    const int parent = skeleton.joint(i).parent;
    if (parent < 0) {
      out->rotations[i] = global.rotations[i];
      out->translations[i] = global.positions[i];
    } else {
      const Quat parent_inverse = global.rotations[parent].conjugate();
      out->rotations[i] = (parent_inverse * global.rotations[i]).normalized();
      out->translations[i] = parent_inverse * (global.positions[i] - global.positions[parent]);
    }
  }
}

Pose inverse_kinematics_local(const Skeleton& skeleton, const GlobalPose& global) {
  Pose pose;
  inverse_kinematics_local(skeleton, global, &pose);
  return pose;
}

Vec3 end_site_position(const Skeleton& skeleton, const GlobalPose& global, int index) {
  const Joint& joint = skeleton.joint(index);
  if (!joint.end_site) return global.positions[index];
  return global.rotations[index] * *joint.end_site + global.positions[index];
}

}  // namespace mib
