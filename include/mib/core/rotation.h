// Rotation conversions: Euler angles in any axis order, quaternions, matrices, and the 6-D
// "forward + up" pair used as a network-friendly rotation representation.
//
// Euler convention (the BVH one): an order lists axes as they appear in a file's channels, e.g.
// Z, X, Y for "Zrotation Xrotation Yrotation", and the rotation is the product
//   R = R_axis0(angle0) * R_axis1(angle1) * R_axis2(angle2),
// i.e. intrinsic rotations applied left to right. Angles are in radians and listed in that same
// order.
//
// Stateless functions; thread-safe.
#ifndef MIB_CORE_ROTATION_H_
#define MIB_CORE_ROTATION_H_

#include <array>
#include <string>
#include <string_view>

#include "mib/core/types.h"

namespace mib {

// An Euler axis order: three axis indices (0 = X, 1 = Y, 2 = Z), all different.
struct EulerOrder {
  std::array<int, 3> axes = {2, 1, 0};  // ZYX by default

  // Parses "XYZ", "zxy", ...; returns false if the text is not a permutation of X, Y, Z.
  static bool parse(std::string_view text, EulerOrder* out);
  std::string name() const;  // "ZXY"
  bool operator==(const EulerOrder&) const = default;
};

// The rotation by `angle` radians about coordinate axis `axis` (0 = X, 1 = Y, 2 = Z).
Quat quat_from_axis_angle(int axis, double angle);

// R = R_a0(angles[0]) * R_a1(angles[1]) * R_a2(angles[2]).
Quat quat_from_euler(const Vec3& angles, const EulerOrder& order);

// Inverse of quat_from_euler: angles such that quat_from_euler(angles, order) equals q (up to
// sign). The middle angle is in [-pi/2, pi/2], the others in (-pi, pi]. At gimbal lock (middle
// angle
// +-pi/2) the first angle takes the whole free rotation and the last is 0.
Vec3 euler_from_quat(const Quat& q, const EulerOrder& order);

// The 6-D representation: the rotated forward axis (R * (0,0,1)) and up axis (R * (0,1,0)).
struct ForwardUp {
  Vec3 forward = Vec3::UnitZ();
  Vec3 up = Vec3::UnitY();
};
ForwardUp forward_up_from_quat(const Quat& q);

// Rebuilds a rotation from any (not necessarily orthonormal) forward and up vectors: z = forward
// normalised, x = up x z normalised, y = z x x (a "look rotation"). Degenerate input (zero forward,
// or up parallel to forward) falls back to the nearest well-defined choice and never yields NaN.
Quat quat_from_forward_up(const Vec3& forward, const Vec3& up);

// Returns q or -q, whichever lies in the same hemisphere as `reference` (dot product >= 0).
Quat quat_align_hemisphere(const Quat& q, const Quat& reference);

// The rotation angle in radians between two orientations, in [0, pi].
double quat_angle_between(const Quat& a, const Quat& b);

// Rotation about the vertical (Y) axis by `angle` radians.
Quat quat_from_yaw(double angle);

inline constexpr double kPi = 3.14159265358979323846;
inline double degrees_to_radians(double degrees) { return degrees * (kPi / 180.0); }
inline double radians_to_degrees(double radians) { return radians * (180.0 / kPi); }

}  // namespace mib

#endif  // MIB_CORE_ROTATION_H_
