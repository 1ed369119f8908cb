// A pose: the local transform of every joint of a skeleton at one instant.
//
// Each joint has a local rotation and a local translation. For joints whose translation is not
// animated the translation equals the skeleton's rest offset; the root's translation is the root
// position. Keeping a full translation per joint (rather than only a root translation) supports
// files that animate every joint's position (the Bandai Namco data does) with one code path.
#ifndef MIB_CORE_POSE_H_
#define MIB_CORE_POSE_H_

#include <vector>

#include "mib/core/types.h"

namespace mib {

class Skeleton;

struct Pose {
  std::vector<Quat> rotations;     // local rotations, one per joint, unit length
  std::vector<Vec3> translations;  // local translations, one per joint

  const Vec3& root_translation() const { return translations[0]; }
  int num_joints() const { return static_cast<int>(rotations.size()); }
};

// The skeleton's rest pose: identity rotations, translations = offsets.
Pose rest_pose(const Skeleton& skeleton);

}  // namespace mib

#endif  // MIB_CORE_POSE_H_
