// The signs of an in-between's quaternions, chosen for a metric that compares them as they are.
//
// A rotation is q or -q alike; L2Q (metrics.h) compares global quaternions without aligning
// their signs, after the reference, whose ground truth is made continuous in time over the whole
// window, from the context through the gap into the key. A method's gap should therefore be
// continuous from the context *and* arrive in the key's hemisphere. Both hold together unless
// the method turns a joint the other way round than the quaternions of the context and key
// imply (their dot product is negative: a turn of more than 180 degrees, or a short turn taken
// the long way); then the sign has to change somewhere, and each frame takes the sign of whichever
// end it leans to, its similarity to each weighed by how near in time that end is. The rotations
// themselves never change, only how they are written.
#ifndef MIB_EVAL_QUATERNION_SIGNS_H_
#define MIB_EVAL_QUATERNION_SIGNS_H_

#include <span>

#include "mib/core/pose.h"

namespace mib::eval {

// Flips local quaternions of `gap` so that every joint's global quaternion (forward kinematics
// over `parents`) is continuous from `before`, or, where that would not arrive in the hemisphere
// of `after`, leans per frame to the nearer end as above. `before` and `after` are not changed.
void choose_quaternion_signs(std::span<const int> parents, const Pose& before, std::span<Pose> gap,
                             const Pose& after);

}  // namespace mib::eval

#endif  // MIB_EVAL_QUATERNION_SIGNS_H_
