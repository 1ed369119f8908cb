// From predicted bones to a skeleton pose: the network predicts every posture bone's world
// position and rotation independently, which need not respect the skeleton's bone lengths. The
// pose is assembled in skeleton order from the root bone down:
//   - the root bone (the hips) takes its predicted position and rotation;
//   - with `restore_lengths`, a bone with exactly one child is turned by the smallest rotation
//     that points it at its child's predicted position (reference-system.md section 7.1), and the
//     child is placed at its rest distance along that direction;
//   - every other bone keeps its predicted world rotation and sits at its rest offset from its
//     parent, so the result is always a valid pose of the skeleton.
// Joints above the root bone (e.g. a world-anchored "joint_Root") keep their transforms in `pose`.
#ifndef MIB_RUNTIME_POSE_ASSEMBLY_H_
#define MIB_RUNTIME_POSE_ASSEMBLY_H_

#include <span>
#include <vector>

#include "mib/core/character_state.h"
#include "mib/core/kinematics.h"
#include "mib/core/skeleton.h"

namespace mib {

class PoseAssembler {
 public:
  PoseAssembler() = default;
  // `bone_joints` are the posture bones (feature_bones order: the root bone first).
  PoseAssembler(const Skeleton& skeleton, std::vector<int> bone_joints);

  // Writes the posture bones of `pose` (sized for the skeleton) from `bones` (one per posture
  // bone, world space). Allocates nothing.
  void assemble(std::span<const BoneState> bones, bool restore_lengths, GlobalPose* pose) const;

  // Recomputes world positions of `joint`'s descendants from their world rotations and rest
  // offsets (after a joint was moved or turned). Uses a scratch buffer: not for concurrent calls.
  void update_descendants(int joint, GlobalPose* pose) const;

 private:
  const Skeleton* skeleton_ = nullptr;
  std::vector<int> bone_joints_;
  std::vector<int> bone_of_joint_;     // -1 for joints that are not posture bones
  std::vector<int> only_child_;        // the single child of a joint, or -1
  mutable std::vector<char> reached_;  // scratch of update_descendants (one assembler per thread)
};

}  // namespace mib

#endif  // MIB_RUNTIME_POSE_ASSEMBLY_H_
