#include "mib/eval/lafan1_windows.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "mib/core/kinematics.h"
#include "mib/core/rotation.h"
#include "mib/offline/error.h"

namespace mib::eval {
namespace {

// The global position of `joint` (its chain from the root only, not the whole skeleton).
void chain_transform(const Skeleton& skeleton, const Pose& pose, int joint, Quat* rotation,
                     Vec3* position) {
  if (joint == 0) {
    *rotation = pose.rotations[0];
    *position = pose.translations[0];
    return;
  }
  Quat parent_rotation;
  Vec3 parent_position;
  chain_transform(skeleton, pose, skeleton.joint(joint).parent, &parent_rotation, &parent_position);
  *position = parent_rotation * pose.translations[static_cast<size_t>(joint)] + parent_position;
  *rotation = parent_rotation * pose.rotations[static_cast<size_t>(joint)];
}

// The rotation taking +X to `direction` (horizontal, unit) about Y, built as the reference's
// quat_between: normalise(1 + x.d, x cross d).
Quat yaw_from_x_to(const Vec3& direction) {
  const Vec3 x = Vec3::UnitX();
  const double w = 1.0 + x.dot(direction);
  if (w < 1e-12) return Quat(0.0, 0.0, 1.0, 0.0);  // opposite: half a turn about Y
  const Vec3 axis = x.cross(direction);
  return Quat(w, axis.x(), axis.y(), axis.z()).normalized();
}

}  // namespace

std::vector<int> window_starts(int num_frames, const WindowScheme& scheme) {
  std::vector<int> starts;
  if (scheme.length <= 0 || scheme.offset <= 0) return starts;
  for (int i = 0; i + scheme.length < num_frames; i += scheme.offset) starts.push_back(i);
  return starts;
}

Vec3 horizontal_facing(const Quat& global_rotation, const Vec3& axis) {
  Vec3 facing = global_rotation * axis;
  facing.y() = 0.0;
  const double norm = facing.norm();
  if (!(norm > 1e-9)) return Vec3::UnitX();
  return facing / norm;
}

Quat global_rotation_of(const Skeleton& skeleton, const Pose& pose, int joint) {
  Quat rotation;
  Vec3 position;
  chain_transform(skeleton, pose, joint, &rotation, &position);
  return rotation;
}

void canonicalise_window(const Skeleton& skeleton, const Canonicalisation& canon,
                         MotionWindow* window) {
  std::vector<Pose>& frames = window->frames;
  if (static_cast<int>(frames.size()) <= canon.key_frame) {
    throw Error("window of " + std::to_string(frames.size()) + " frames has no key frame " +
                std::to_string(canon.key_frame));
  }
  // Centring: a translation of joint 0 moves every joint, the root bone included, by the same.
  double sum_x = 0.0;
  double sum_z = 0.0;
  Quat key_rotation = Quat::Identity();
  for (size_t f = 0; f < frames.size(); ++f) {
    Quat rotation;
    Vec3 position;
    chain_transform(skeleton, frames[f], canon.root_joint, &rotation, &position);
    sum_x += position.x();
    sum_z += position.z();
    if (static_cast<int>(f) == canon.key_frame) key_rotation = rotation;
  }
  const double count = static_cast<double>(frames.size());
  const Vec3 centre(sum_x / count, 0.0, sum_z / count);
  // Facing: rotating the world about the origin rotates joint 0's global transform only.
  const Quat to_front =
      yaw_from_x_to(horizontal_facing(key_rotation, canon.facing_axis)).conjugate();
  for (Pose& pose : frames) {
    pose.translations[0] = to_front * (pose.translations[0] - centre);
    pose.rotations[0] = to_front * pose.rotations[0];
  }
}

std::vector<MotionWindow> cut_windows(const Clip& clip, int clip_index, const WindowScheme& scheme,
                                      const Canonicalisation& canon, int keep_frames) {
  std::vector<MotionWindow> windows;
  for (const int start : window_starts(clip.num_frames(), scheme)) {
    MotionWindow window;
    window.clip_index = clip_index;
    window.start = start;
    window.frames.assign(clip.frames.begin() + start, clip.frames.begin() + start + scheme.length);
    canonicalise_window(clip.skeleton, canon, &window);
    if (keep_frames > 0 && keep_frames < scheme.length) {
      window.frames.resize(static_cast<size_t>(keep_frames));
    }
    windows.push_back(std::move(window));
  }
  return windows;
}

Vec3 derive_facing_axis(const Skeleton& skeleton, const SkeletonProfile& profile,
                        const std::vector<const Pose*>& frames) {
  auto index_of = [&](const std::string& name, const char* field) {
    const int index = skeleton.find(name);
    if (index < 0) {
      throw Error(std::string("profile ") + field + " bone '" + name + "' is not in the skeleton");
    }
    return index;
  };
  const int root = index_of(profile.root_bone, "root_bone");
  std::vector<int> bones;
  if (profile.facing == FacingMethod::kNeckHips) {
    bones = {index_of(profile.neck, "neck")};
  } else {
    bones = {index_of(profile.left_hip, "left_hip"), index_of(profile.right_hip, "right_hip"),
             index_of(profile.left_shoulder, "left_shoulder"),
             index_of(profile.right_shoulder, "right_shoulder")};
  }
  Vec3 sum = Vec3::Zero();
  GlobalPose global;
  for (const Pose* pose : frames) {
    forward_kinematics(skeleton, *pose, &global);
    Vec3 forward;
    if (profile.facing == FacingMethod::kNeckHips) {
      forward = global.positions[static_cast<size_t>(bones[0])] -
                global.positions[static_cast<size_t>(root)];
    } else {
      auto p = [&](int i) {
        return global.positions[static_cast<size_t>(bones[static_cast<size_t>(i)])];
      };
      const Vec3 across = (p(0) - p(1)) + (p(2) - p(3));  // character's right to left
      forward = across.cross(Vec3::UnitY());              // right-handed, Y up: left x up = front
    }
    forward.y() = 0.0;
    if (!(forward.norm() > 1e-9)) continue;
    sum += global.rotations[static_cast<size_t>(root)].conjugate() * forward.normalized();
  }
  if (!(sum.norm() > 1e-9)) {
    throw Error("cannot find the facing direction of root bone '" + profile.root_bone +
                "' from the profile's facing bones");
  }
  Vec3 axis = sum.normalized();
  int best = 0;
  for (int a = 1; a < 3; ++a) {
    if (std::abs(axis[a]) > std::abs(axis[best])) best = a;
  }
  if (std::abs(axis[best]) > std::cos(degrees_to_radians(30.0))) {
    const double sign = axis[best] > 0.0 ? 1.0 : -1.0;
    axis = Vec3::Zero();
    axis[best] = sign;
  }
  return axis;
}

}  // namespace mib::eval
