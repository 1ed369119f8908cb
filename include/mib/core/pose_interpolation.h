// Interpolation between two poses as the LaFAN1 benchmark's baseline does it: local translations
// lerped, local rotations slerped with the reference's slerp (the end flipped into the start's
// hemisphere; nearly equal rotations, 1 - |dot| < 0.01, blended linearly and renormalised, which
// differs from a true slerp by up to ~1e-4 and matters at the benchmark's precision).
//
// One implementation for the interpolation baseline (eval/baselines.h) and for the learned
// residual interpolation (runtime/delta_model.h), which adds its corrections to exactly this pose.
#ifndef MIB_CORE_POSE_INTERPOLATION_H_
#define MIB_CORE_POSE_INTERPOLATION_H_

#include "mib/core/pose.h"
#include "mib/core/types.h"

namespace mib {

// The reference's slerp from `a` (t = 0) to `b` (t = 1).
Quat reference_slerp(const Quat& a, const Quat& b, double t);

// `start` at t = 0, `end` at t = 1; both must have the same number of joints.
Pose interpolate_pose(const Pose& start, const Pose& end, double t);

}  // namespace mib

#endif  // MIB_CORE_POSE_INTERPOLATION_H_
