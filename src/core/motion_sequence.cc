#include "mib/core/motion_sequence.h"

#include <cmath>

#include "mib/core/clip_ops.h"
#include "mib/core/mirror.h"

namespace mib {

bool build_motion_sequence(const Clip& source, const SkeletonProfile& profile,
                           const MotionSequenceOptions& options, MotionSequence* out,
                           std::string* error) {
  if (source.num_frames() == 0) {
    *error = "the clip has no frames";
    return false;
  }
  if (std::string problem = source.validate(); !problem.empty()) {
    *error = "invalid clip: " + problem;
    return false;
  }
  if (!(profile.unit_scale > 0.0) || !(profile.frame_rate > 0.0)) {
    *error = "the profile's unit_scale and frame_rate must be positive";
    return false;
  }
  MotionSequence sequence;
  sequence.mirrored = options.mirrored;
  sequence.clip = source;
  scale_clip(&sequence.clip, profile.unit_scale);
  if (std::abs(sequence.clip.fps() - profile.frame_rate) > 1e-3 * profile.frame_rate) {
    sequence.clip = resample(sequence.clip, profile.frame_rate);
  }
  if (!resolve_root_bones(profile, sequence.clip.skeleton, &sequence.root_bones, error)) {
    return false;
  }
  if (!resolve_contact_sensors(profile, sequence.clip.skeleton, &sequence.sensors, error)) {
    return false;
  }
  if (options.mirrored) {
    MirrorMap map;
    if (profile.mirror_pairs.empty()) {
      map = mirror_map_from_names(sequence.clip.skeleton);
    } else if (!mirror_map_from_pairs(sequence.clip.skeleton, profile.mirror_pairs, &map, error)) {
      *error = "profile field \"mirror_pairs\": " + *error;
      return false;
    }
    sequence.clip = mirror_clip(sequence.clip, map, profile.mirror_axis);
  }
  make_quaternions_continuous(&sequence.clip);
  const Skeleton& skeleton = sequence.clip.skeleton;
  sequence.poses.resize(sequence.clip.num_frames());
  for (int f = 0; f < sequence.clip.num_frames(); ++f) {
    forward_kinematics(skeleton, sequence.clip.frames[f], &sequence.poses[f]);
  }
  sequence.roots = compute_root_series(sequence.poses, sequence.root_bones, sequence.clip.fps(),
                                       options.root_smoothing);
  sequence.contacts =
      detect_contacts(skeleton, sequence.poses, sequence.sensors, sequence.clip.fps());
  *out = std::move(sequence);
  return true;
}

Eigen::MatrixXf root_relative_joint_velocities(const MotionSequence& sequence) {
  const int n = sequence.num_frames();
  const int joints = sequence.clip.skeleton.num_joints();
  Eigen::MatrixXf velocities(n, 3 * joints);
  if (n == 0) return velocities;
  const double fps = sequence.fps();
  for (int i = 0; i < n; ++i) {
    // Forward difference on the first frame, backward elsewhere.
    const int a = i > 0 ? i - 1 : 0;
    const int b = i > 0 ? i : std::min(1, n - 1);
    const RootTransform& root_a = sequence.roots.roots[a];
    const RootTransform& root_b = sequence.roots.roots[b];
    for (int j = 0; j < joints; ++j) {
      const Vec3 v = (root_b.point_to_local(sequence.poses[b].positions[j]) -
                      root_a.point_to_local(sequence.poses[a].positions[j])) *
                     fps;
      velocities.block<1, 3>(i, 3 * j) = v.cast<float>().transpose();
    }
  }
  return velocities;
}

}  // namespace mib
