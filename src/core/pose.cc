#include "mib/core/pose.h"

#include "mib/core/skeleton.h"

namespace mib {

Pose rest_pose(const Skeleton& skeleton) {
  Pose pose;
  pose.rotations.assign(skeleton.num_joints(), Quat::Identity());
  pose.translations.resize(skeleton.num_joints());
  for (int i = 0; i < skeleton.num_joints(); ++i) pose.translations[i] = skeleton.joint(i).offset;
  return pose;
}

}  // namespace mib
