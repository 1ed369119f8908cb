// Forward kinematics (local -> global) and its inverse (global -> local).
//
// A global transform maps a joint's frame into world space: p_world = rotation * p_joint +
// position. These functions write into caller-owned outputs and, once the outputs have the right
// size, allocate nothing, so they can run per frame.
#ifndef MIB_CORE_KINEMATICS_H_
#define MIB_CORE_KINEMATICS_H_

#include <span>
#include <vector>

#include "mib/core/pose.h"
#include "mib/core/skeleton.h"
#include "mib/core/types.h"

namespace mib {

struct GlobalPose {
  std::vector<Quat> rotations;  // world rotation of each joint
  std::vector<Vec3> positions;  // world position of each joint
};

// Local -> global. `out` is resized to the skeleton's joint count.
void forward_kinematics(const Skeleton& skeleton, const Pose& pose, GlobalPose* out);
GlobalPose forward_kinematics(const Skeleton& skeleton, const Pose& pose);
// The same from each joint's parent alone (-1 for the root; parents before children), for a model
// that stores its joint tree but no Skeleton (runtime/delta_model.h).
void forward_kinematics(std::span<const int> parents, const Pose& pose, GlobalPose* out);

// Global -> local: the pose whose forward kinematics gives `global` (exactly, up to rounding).
void inverse_kinematics_local(const Skeleton& skeleton, const GlobalPose& global, Pose* out);
Pose inverse_kinematics_local(const Skeleton& skeleton, const GlobalPose& global);

// World position of joint `index`'s end site; the joint's own position if it has none.
Vec3 end_site_position(const Skeleton& skeleton, const GlobalPose& global, int index);

}  // namespace mib

#endif  // MIB_CORE_KINEMATICS_H_
