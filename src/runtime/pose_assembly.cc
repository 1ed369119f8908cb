#include "mib/runtime/pose_assembly.h"

#include <algorithm>

namespace mib {

PoseAssembler::PoseAssembler(const Skeleton& skeleton, std::vector<int> bone_joints)
    : skeleton_(&skeleton), bone_joints_(std::move(bone_joints)) {
  const int n = skeleton.num_joints();
  bone_of_joint_.assign(static_cast<size_t>(n), -1);
  for (size_t b = 0; b < bone_joints_.size(); ++b) {
    bone_of_joint_[static_cast<size_t>(bone_joints_[b])] = static_cast<int>(b);
  }
  only_child_.assign(static_cast<size_t>(n), -1);
  reached_.assign(static_cast<size_t>(n), 0);
  std::vector<int> child_count(static_cast<size_t>(n), 0);
  for (int j = 1; j < n; ++j) {
    const int parent = skeleton.joint(j).parent;
    ++child_count[static_cast<size_t>(parent)];
    only_child_[static_cast<size_t>(parent)] = j;
  }
  for (int j = 0; j < n; ++j) {
    const int child = only_child_[static_cast<size_t>(j)];
    // A bone can only be aimed at a child that is predicted and not at the bone's own position.
    if (child_count[static_cast<size_t>(j)] != 1 ||
        bone_of_joint_[static_cast<size_t>(child)] < 0 ||
        skeleton.joint(child).offset.squaredNorm() < 1e-12) {
      only_child_[static_cast<size_t>(j)] = -1;
    }
  }
}

void PoseAssembler::assemble(std::span<const BoneState> bones, bool restore_lengths,
                             GlobalPose* pose) const {
  const Skeleton& skeleton = *skeleton_;
  for (size_t b = 0; b < bone_joints_.size(); ++b) {
    const int j = bone_joints_[b];
    const BoneState& bone = bones[b];
    Quat rotation = quat_from_forward_up(bone.forward, bone.up);
    const int parent = skeleton.joint(j).parent;
    Vec3 position = bone.position;
    if (b > 0 && parent >= 0) {
      position = pose->positions[static_cast<size_t>(parent)] +
                 pose->rotations[static_cast<size_t>(parent)] * skeleton.joint(j).offset;
    }
    const int child = only_child_[static_cast<size_t>(j)];
    if (restore_lengths && child >= 0) {
      const Vec3 rest_direction = rotation * skeleton.joint(child).offset;
      const Vec3 wanted =
          bones[static_cast<size_t>(bone_of_joint_[static_cast<size_t>(child)])].position -
          position;
      if (wanted.squaredNorm() > 1e-12) {
        rotation = (Quat::FromTwoVectors(rest_direction, wanted) * rotation).normalized();
      }
    }
    pose->positions[static_cast<size_t>(j)] = position;
    pose->rotations[static_cast<size_t>(j)] = rotation;
  }
}

void PoseAssembler::update_descendants(int joint, GlobalPose* pose) const {
  const Skeleton& skeleton = *skeleton_;
  // Parents come before children, so one pass in index order after `joint` suffices; a joint is a
  // descendant when its parent was reached.
  std::vector<char>& reached = reached_;
  std::fill(reached.begin(), reached.end(), 0);
  reached[static_cast<size_t>(joint)] = 1;
  for (int j = joint + 1; j < skeleton.num_joints(); ++j) {
    const int parent = skeleton.joint(j).parent;
    if (parent < 0 || !reached[static_cast<size_t>(parent)]) continue;
    reached[static_cast<size_t>(j)] = 1;
    pose->positions[static_cast<size_t>(j)] =
        pose->positions[static_cast<size_t>(parent)] +
        pose->rotations[static_cast<size_t>(parent)] * skeleton.joint(j).offset;
  }
}

}  // namespace mib
