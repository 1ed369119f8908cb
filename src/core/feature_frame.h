// Internal to the feature encoders and decoders: the frames features are expressed in, and the
// packing of root and bone values, so that encoding and decoding are written once and stay exact
// inverses of each other.
#ifndef MIB_SRC_CORE_FEATURE_FRAME_H_
#define MIB_SRC_CORE_FEATURE_FRAME_H_

#include "mib/core/character_root.h"
#include "mib/core/character_state.h"
#include "mib/core/types.h"

namespace mib::internal {

// A frame with a yaw rotation R and an origin: local = R^T (p - origin) for points, R^T d for
// directions. The matrix is formed once per frame, not per value.
struct FeatureFrame {
  Mat3 rotation;  // R
  Mat3 to_local;  // R^T
  Vec3 origin;

  explicit FeatureFrame(const RootTransform& root)
      : rotation(root.rotation.toRotationMatrix()),
        to_local(rotation.transpose()),
        origin(root.position) {}

  Vec3 point_to_local(const Vec3& p) const { return to_local * (p - origin); }
  Vec3 direction_to_local(const Vec3& d) const { return to_local * d; }
  Vec3 point_to_world(const Vec3& p) const { return rotation * p + origin; }
  Vec3 direction_to_world(const Vec3& d) const { return rotation * d; }
};

inline void put_xz(float* out, const Vec3& v) {
  out[0] = static_cast<float>(v.x());
  out[1] = static_cast<float>(v.z());
}

inline void put_xyz(float* out, const Vec3& v) {
  out[0] = static_cast<float>(v.x());
  out[1] = static_cast<float>(v.y());
  out[2] = static_cast<float>(v.z());
}

inline Vec3 get_xz(const float* in) { return Vec3(in[0], 0.0, in[1]); }
inline Vec3 get_xyz(const float* in) { return Vec3(in[0], in[1], in[2]); }

// pos.xz, dir.xz, vel.xz of a root (or trajectory key) in `frame`.
inline void put_root(float* out, const FeatureFrame& frame, const Vec3& position,
                     const Vec3& direction, const Vec3& velocity) {
  put_xz(out, frame.point_to_local(position));
  put_xz(out + 2, frame.direction_to_local(direction));
  put_xz(out + 4, frame.direction_to_local(velocity));
}

// pos, fwd, up, vel of a bone; `frame` gives the rotation, `origin` the position origin (the root
// position, or the target bone's position in target joint space).
inline void put_bone(float* out, const FeatureFrame& frame, const Vec3& origin,
                     const BoneState& bone) {
  put_xyz(out, frame.to_local * (bone.position - origin));
  put_xyz(out + 3, frame.to_local * bone.forward);
  put_xyz(out + 6, frame.to_local * bone.up);
  put_xyz(out + 9, frame.to_local * bone.velocity);
}

// The inverse of put_bone. Forward and up are normalised (the network's are not exactly unit).
inline void get_bone(const float* in, const FeatureFrame& frame, const Vec3& origin,
                     BoneState* bone) {
  bone->position = frame.rotation * get_xyz(in) + origin;
  const Vec3 forward = frame.rotation * get_xyz(in + 3);
  const Vec3 up = frame.rotation * get_xyz(in + 6);
  bone->forward = forward.squaredNorm() > 1e-24 ? Vec3(forward.normalized()) : Vec3::UnitZ();
  bone->up = up.squaredNorm() > 1e-24 ? Vec3(up.normalized()) : Vec3::UnitY();
  bone->velocity = frame.rotation * get_xyz(in + 9);
}

}  // namespace mib::internal

#endif  // MIB_SRC_CORE_FEATURE_FRAME_H_
