// The character root: the ground-projected hips with a horizontal facing, per frame of a clip, and
// the 13-key root trajectory over +-1 s that the in-betweening network reads and predicts.
//
// This is the single implementation of root and trajectory extraction; dataset building and the
// runtime both call it, so their features cannot drift apart.
//
// The root of a pose:
//   - position: the hips' world position with y = 0 (the ground plane);
//   - facing: for bipeds the horizontal direction perpendicular to the averaged "left" vectors
//     (left hip - right hip) and (left shoulder - right shoulder); for quadrupeds the horizontal
//     projection of neck - hips;
//   - rotation: the yaw that takes local +Z to the facing.
// Optionally smoothed over a +-1 s window with a Gaussian whose sharpness grows with the turning
// rate, so straight walking gets a steady root and fast turns stay responsive.
//
// Outside the clip, root positions are extrapolated by point reflection (2 p(boundary) -
// p(mirrored time)) and rotations reflected in time, so windows near the clip ends stay plausible.
#ifndef MIB_CORE_CHARACTER_ROOT_H_
#define MIB_CORE_CHARACTER_ROOT_H_

#include <array>
#include <string>
#include <vector>

#include "mib/core/kinematics.h"
#include "mib/core/profile.h"
#include "mib/core/skeleton.h"
#include "mib/core/types.h"

namespace mib {

// Joint indices of the bones a profile names for the root, resolved against one skeleton.
struct RootBones {
  int hips = -1;
  FacingMethod facing = FacingMethod::kHipsAndShoulders;
  int left_hip = -1, right_hip = -1, left_shoulder = -1, right_shoulder = -1;  // bipeds
  int neck = -1;                                                               // quadrupeds
};

// False (with *error naming the profile field and bone) if a bone the facing method needs is
// missing.
bool resolve_root_bones(const SkeletonProfile& profile, const Skeleton& skeleton, RootBones* out,
                        std::string* error);

// A root frame: a ground position and a yaw-only rotation.
struct RootTransform {
  Vec3 position = Vec3::Zero();
  Quat rotation = Quat::Identity();

  Vec3 forward() const { return rotation * Vec3::UnitZ(); }
  // World -> root frame, and back.
  Vec3 point_to_local(const Vec3& p) const { return rotation.conjugate() * (p - position); }
  Vec3 direction_to_local(const Vec3& d) const { return rotation.conjugate() * d; }
  Vec3 point_to_world(const Vec3& p) const { return rotation * p + position; }
  Vec3 direction_to_world(const Vec3& d) const { return rotation * d; }
};

// The root of one pose without smoothing. When the facing bones give no horizontal direction
// (e.g. a character lying along the vertical), `fallback_forward` is used.
RootTransform raw_root(const GlobalPose& pose, const RootBones& bones,
                       const Vec3& fallback_forward = Vec3::UnitZ());

struct RootSmoothingOptions {
  bool enabled = true;
  double window_s = 1.0;  // half-width of the smoothing window, seconds
};

// Per-frame roots and root velocities of a sequence of global poses sampled at `fps`.
struct RootSeries {
  std::vector<RootTransform> roots;
  std::vector<Vec3> velocities;  // backward difference of the root position, units per second
  double fps = 30.0;

  int size() const { return static_cast<int>(roots.size()); }
  // Root and velocity at any time (seconds from frame 0), interpolated between frames, reflected
  // outside the clip.
  RootTransform root_at_time(double time) const;
  Vec3 velocity_at_time(double time) const;
};

RootSeries compute_root_series(const std::vector<GlobalPose>& poses, const RootBones& bones,
                               double fps, const RootSmoothingOptions& options = {});

// Index reflection: -i for i < 0, 2(n - 1) - i for i >= n (repeated until inside), n >= 1.
int reflect_index(int index, int n);

// The trajectory window: 13 keys at times (k - 6) / 6 s around a frame; key 6 is the frame itself.
inline constexpr int kTrajectoryKeys = 13;
inline constexpr int kTrajectoryPivot = 6;
inline double trajectory_key_time(int key) { return (key - kTrajectoryPivot) / 6.0; }

struct TrajectoryKey {
  Vec3 position = Vec3::Zero();    // ground position
  Vec3 direction = Vec3::UnitZ();  // facing (unit, horizontal)
  Vec3 velocity = Vec3::Zero();    // root velocity
};
using Trajectory = std::array<TrajectoryKey, kTrajectoryKeys>;

// World-space trajectory around `frame`.
Trajectory trajectory_window(const RootSeries& series, int frame);

// The trajectory expressed in the frame of `root` (positions as points, the rest as directions).
Trajectory trajectory_to_local(const Trajectory& world, const RootTransform& root);

}  // namespace mib

#endif  // MIB_CORE_CHARACTER_ROOT_H_
