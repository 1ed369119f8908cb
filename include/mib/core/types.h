// Basic math types of the motion core.
//
// The motion core works in double precision: motion-capture files carry positions of several metres
// in centimetres, and a read -> write -> read round trip must keep global joint positions within
// 1e-4 cm, which float cannot promise far from the origin. The runtime network converts to float at
// its own boundary.
//
// Conventions used everywhere in mib:
//   - right-handed coordinates, Y up;
//   - quaternions are Eigen's (w, x, y, z) and rotate column vectors: v' = q * v;
//   - a local transform maps a child's frame into its parent's frame: p_parent = R * p_child + t;
//   - angles are radians unless a name says degrees.
#ifndef MIB_CORE_TYPES_H_
#define MIB_CORE_TYPES_H_

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace mib {

using Vec3 = Eigen::Vector3d;
using Quat = Eigen::Quaterniond;
using Mat3 = Eigen::Matrix3d;

}  // namespace mib

#endif  // MIB_CORE_TYPES_H_
