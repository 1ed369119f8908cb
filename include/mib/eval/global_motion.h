// The global (world) rotations and positions of a short run of poses, as the metrics score them.
//
// The LaFAN1 benchmark runs forward kinematics with fixed bone offsets (those of the first frame
// of the first training window), letting only the root move by its translation, so that a method
// is not scored on bone lengths it was never asked to predict. `ScoringKinematics` carries that
// choice: with `fixed_offsets` set, every joint but the root takes its translation from there;
// without, the poses' own translations are used (skeletons that animate all joints' positions).
#ifndef MIB_EVAL_GLOBAL_MOTION_H_
#define MIB_EVAL_GLOBAL_MOTION_H_

#include <optional>
#include <span>
#include <vector>

#include "mib/core/pose.h"
#include "mib/core/skeleton.h"
#include "mib/core/types.h"

namespace mib::eval {

// Frame-major: element [frame * num_joints + joint].
struct GlobalMotion {
  int num_frames = 0;
  int num_joints = 0;
  std::vector<Quat> rotations;
  std::vector<Vec3> positions;

  const Quat& rotation(int frame, int joint) const { return rotations[index(frame, joint)]; }
  const Vec3& position(int frame, int joint) const { return positions[index(frame, joint)]; }
  size_t index(int frame, int joint) const {
    return static_cast<size_t>(frame) * static_cast<size_t>(num_joints) +
           static_cast<size_t>(joint);
  }
};

struct ScoringKinematics {
  const Skeleton* skeleton = nullptr;
  std::optional<std::vector<Vec3>> fixed_offsets;  // one per joint; the root's entry is unused
};

// Forward kinematics of every pose. Allocation happens only when `out` must grow.
void global_motion(const ScoringKinematics& kinematics, std::span<const Pose> poses,
                   GlobalMotion* out);
GlobalMotion global_motion(const ScoringKinematics& kinematics, std::span<const Pose> poses);

}  // namespace mib::eval

#endif  // MIB_EVAL_GLOBAL_MOTION_H_
