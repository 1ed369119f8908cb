#include "mib/core/clip_ops.h"

#include <algorithm>
#include <cmath>

#include "mib/core/kinematics.h"
#include "mib/core/rotation.h"

namespace mib {

void make_quaternions_continuous(Clip* clip) {
  for (int f = 1; f < clip->num_frames(); ++f) {
    const Pose& previous = clip->frames[f - 1];
    Pose& current = clip->frames[f];
    for (int j = 0; j < current.num_joints(); ++j) {
      current.rotations[j] = quat_align_hemisphere(current.rotations[j], previous.rotations[j]);
    }
  }
}

Clip resample(const Clip& clip, double fps) {
  Clip out;
  out.skeleton = clip.skeleton;
  out.frame_time = 1.0 / fps;
  const int n = clip.num_frames();
  if (n == 0) return out;
  const double span = (n - 1) * clip.frame_time;
  // Frame times in files are rounded (BVH writes 0.0333333), so a span may fall short of a whole
  // number of target frames by a sliver; a hundredth of a frame of slack keeps the last frame.
  const int count = static_cast<int>(std::floor(span * fps + 1e-2)) + 1;
  out.frames.resize(count);
  for (int k = 0; k < count; ++k) {
    // Source position in frames; clamp so rounding never reads past the last frame.
    const double source = std::min<double>(k * out.frame_time / clip.frame_time, n - 1);
    const int i0 = std::min(static_cast<int>(std::floor(source)), n - 1);
    const int i1 = std::min(i0 + 1, n - 1);
    const double alpha = source - i0;
    const Pose& a = clip.frames[i0];
    const Pose& b = clip.frames[i1];
    Pose& pose = out.frames[k];
    pose.rotations.resize(a.rotations.size());
    pose.translations.resize(a.translations.size());
    for (size_t j = 0; j < a.rotations.size(); ++j) {
      pose.rotations[j] = a.rotations[j].slerp(alpha, b.rotations[j]).normalized();
      pose.translations[j] = (1.0 - alpha) * a.translations[j] + alpha * b.translations[j];
    }
  }
  make_quaternions_continuous(&out);
  return out;
}

Clip reverse_clip(const Clip& clip) {
  Clip out = clip;
  std::reverse(out.frames.begin(), out.frames.end());
  return out;
}

void scale_clip(Clip* clip, double factor) {
  for (int j = 0; j < clip->skeleton.num_joints(); ++j) {
    Joint& joint = clip->skeleton.mutable_joint(j);
    joint.offset *= factor;
    if (joint.end_site) *joint.end_site *= factor;
  }
  for (Pose& pose : clip->frames) {
    for (Vec3& t : pose.translations) t *= factor;
  }
}

const char* guess_length_unit(const Clip& clip) {
  const Skeleton& skeleton = clip.skeleton;
  if (skeleton.num_joints() == 0) return "unknown";
  const Pose pose = clip.frames.empty() ? rest_pose(skeleton) : clip.frames.front();
  const GlobalPose global = forward_kinematics(skeleton, pose);
  Vec3 low = Vec3::Constant(INFINITY);
  Vec3 high = Vec3::Constant(-INFINITY);
  for (int j = 0; j < skeleton.num_joints(); ++j) {
    for (const Vec3& p : {global.positions[j], end_site_position(skeleton, global, j)}) {
      low = low.cwiseMin(p);
      high = high.cwiseMax(p);
    }
  }
  // The standing height (Y extent), not the largest box side: some rigs keep a ground-level root
  // joint at the origin while the body stands metres away, which would inflate the box.
  const double extent = high.y() - low.y();
  if (!std::isfinite(extent) || extent <= 0.0) return "unknown";
  if (extent <= 5.0) return "m";
  if (extent <= 400.0) return "cm";
  if (extent <= 5000.0) return "mm";
  return "unknown";
}

}  // namespace mib
